# 3D lidar SLAM on the simulator's KAIST layout (issue 10): the left VLP-16
# scans through lidar_odometry (pose source, base = vehicle frame via
# Vehicle2LeftVLP.txt), icp_3d loop closure and the point-cloud map. The run
# reports ATE against global_pose.csv.
#   omnimapper simulate --world campus --sensors lidar3d,odometry --seed 1 \
#       --config configs/simulate_campus_lidar.yaml -o out/sim_campus_lidar
#   omnimapper run configs/sim_kaist_lidar.yaml         # reads out/sim_campus_lidar/kaist
#   omnimapper eval out/sim_campus_lidar/kaist/ground_truth.tum \
#       omnimapper_output/sim_kaist_lidar/trajectory.tum --align se3
dataset:
  type: kaist                          # docs/plugins/kaist.md
  path: ../out/sim_campus_lidar/kaist  # relative to this file; or --dataset
  params: {sensors: [velodyne_left]}

plugins:
  - type: lidar_odometry               # docs/plugins/lidar_odometry.md
    name: lidar
    sensors: [velodyne_left]
    params:
      max_range: 100.0
      min_range: 1.0
      keyframe_distance: 1.0           # one pose per metre
      map_voxel: 0.5
  - type: icp_3d                       # docs/plugins/icp_3d.md
    name: loops
    sensors: [velodyne_left]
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
  dir: omnimapper_output/sim_kaist_lidar
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: pointcloud_map, name: map, params: {formats: [pcd, ply], voxel: 0.5}}
    - {type: graph, name: graph}

logging:
  level: info
