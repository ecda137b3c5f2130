# Subset of configs/kaist_lidar_imu_gnss.yaml for the docs/benchmarks.md comparison: lidar odometry + VRS GPS.
dataset:
  type: kaist                          # docs/plugins/kaist.md
  path: ../out/sim_kaist/kaist         # relative to this file; or --dataset
  params:
    sensors: [velodyne_left, vrs_gps]
    vrs_fix_only: true                 # RTK fixed rows only

plugins:
  - type: lidar_odometry               # docs/plugins/lidar_odometry.md (pose source)
    name: lidar
    sensors: [velodyne_left]
    params:
      max_range: 100.0
      min_range: 1.0
      keyframe_distance: 1.0           # one pose per metre
      map_voxel: 0.5
  - type: gps                          # docs/plugins/gps.md: per-fix sigmas of vrs_gps.csv
    name: vrs
    sensors: [vrs_gps]

mapper:
  dimension: 3
  anchor: {mode: none}                 # the GPS fixes the map in ENU
  max_source_wait: 2.0

backend:
  mode: sliding                        # active window per update, full batch at the end

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/kaist_lidar_gps
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}

logging:
  level: info
