# ModuSLAM's KAIST pipeline (issue 12) on the simulator's KAIST layout:
# lidar odometry (KISS-ICP approach) + preintegrated IMU with velocity and
# bias states + VRS GPS (RTK fixed rows only, fix_state 4) + wheel encoders.
#   omnimapper simulate --world campus --sensors lidar3d,imu,gps,odometry --seed 1 \
#       --config configs/simulate_campus_lidar.yaml -o out/sim_kaist
#   omnimapper run configs/kaist_lidar_imu_gnss.yaml        # reads out/sim_kaist/kaist
# On a real KAIST Urban sequence: --dataset <sequence folder> (the same layout).
# The subsets of docs/benchmarks.md drop plugin entries from this file.
dataset:
  type: kaist                          # docs/plugins/kaist.md
  path: ../out/sim_kaist/kaist         # relative to this file; or --dataset
  params:
    sensors: [velodyne_left, imu, vrs_gps, encoder]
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
  - type: imu_preintegration           # docs/plugins/imu_preintegration.md
    name: imu
    sensors: [imu]
    params:
      initial_state: static            # gravity alignment over the first 0.1 s
      static_window: 0.1
      initial_velocity_sigma: 20.0     # the vehicle may already move: no real velocity prior
      initial_gyro_bias_sigma: 0.01
      initial_accel_bias_sigma: 0.5
  - type: odometry                     # docs/plugins/odometry.md: wheel encoders
    name: wheels
    sensors: [encoder]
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
  dir: omnimapper_output/kaist_lidar_imu_gnss
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}

logging:
  level: info
