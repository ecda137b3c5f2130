# 3D lidar SLAM on the simulator's PCD sequence (issue 10): KISS-ICP-style
# lidar odometry on the VLP-16 scans as the pose source, icp_3d loop closure
# (Scan Context + GICP), and the keyframe clouds as a map. The campus loop is
# 500 m long and ends where it started.
#   omnimapper simulate --world campus --sensors lidar3d,odometry --seed 1 \
#       --config configs/simulate_campus_lidar.yaml -o out/sim_campus_lidar
#   omnimapper run configs/sim_pcd_lidar.yaml           # reads out/sim_campus_lidar/pcd
#   omnimapper eval out/sim_campus_lidar/pcd/ground_truth.tum \
#       omnimapper_output/sim_pcd_lidar/trajectory.tum --align se3
# Points and poses are in the lidar frame (docs/simulator.md, pcd/).
dataset:
  type: pcd_sequence                   # docs/plugins/pcd_sequence.md
  path: ../out/sim_campus_lidar/pcd    # relative to this file; or --dataset
  params: {sensor: velodyne}

plugins:
  - type: lidar_odometry               # docs/plugins/lidar_odometry.md
    name: lidar
    sensors: [velodyne]
    params:
      max_range: 100.0
      min_range: 1.0
      keyframe_distance: 1.0           # one pose per metre
      map_voxel: 0.5
  - type: icp_3d                       # docs/plugins/icp_3d.md
    name: loops
    sensors: [velodyne]
    params:
      keyframe_distance: 4.0
      loop_radius: 15.0
      min_time_gap: 30.0

mapper:
  dimension: 3

backend:
  mode: sliding

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/sim_pcd_lidar
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: pointcloud_map, name: map, params: {formats: [pcd, ply], voxel: 0.5}}
    - {type: graph, name: graph}

logging:
  level: info
