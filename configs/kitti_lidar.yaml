# 3D lidar odometry on real KITTI Velodyne scans (issue 10): KISS-ICP-style
# scan-to-map ICP as the continuous pose source, the keyframe clouds as a map.
#   omnimapper run configs/kitti_lidar.yaml                       # the 21 scans in ../shared/data
#   omnimapper run configs/kitti_lidar.yaml --dataset /path/to/sequences/00
#       (set ground_truth / first_frame for another sequence, or drop them)
#   omnimapper eval omnimapper_output/kitti_lidar/ground_truth.tum \
#       omnimapper_output/kitti_lidar/trajectory.tum --align se3
# Every key is documented in docs/config.md; the plugins in docs/plugins/.
dataset:
  type: kitti_velodyne                 # docs/plugins/kitti_velodyne.md
  path: ../../shared/data/lidar3d/kitti00_velodyne_80_100   # relative to this file
  params:
    sensor: velodyne
    ground_truth: ../../trajectories/KITTI_00_gt.txt       # relative to the dataset path

plugins:
  - type: lidar_odometry               # docs/plugins/lidar_odometry.md
    name: lidar
    sensors: [velodyne]
    params:
      max_range: 100.0                 # KISS-ICP's KITTI settings: 1 m map voxels
      min_range: 5.0                   # the car itself
      vertical_angle_correction_deg: 0.205   # KITTI's known calibration error
      map_voxel: 0.25

mapper:
  dimension: 3

backend:
  mode: sliding

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/kitti_lidar
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: pointcloud_map, name: map, params: {formats: [pcd, ply], voxel: 0.2}}
    - {type: graph, name: graph}

logging:
  level: info
