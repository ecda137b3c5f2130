# configs/kaist_lidar_imu_gnss.yaml in fixed-lag mode (issue 12: flat memory
# over the whole run). Same sensors and plugins; what differs and why
# (measured in docs/benchmarks.md, "fixed lag"):
#   - backend fixed_lag with window_size = lag: a pose that leaves the active
#     window before it is marginalised freezes its IMU cluster (velocity, bias)
#     at an unconverged value and the marginal prior keeps that error
#     (lag 100: window_size 20 -> ATE 0.175 m, window_size 100 -> 0.009 m);
#   - mapper.history bounded (the default with fixed_lag): retired poses keep
#     only their final estimate;
#   - lidar_odometry attach_clouds false: no map output here, and a voxelised
#     cloud per keyframe is the one thing that grows with the run.
#   omnimapper simulate --world campus --sensors lidar3d,imu,gps,odometry --seed 1 \
#       --config configs/simulate_campus_lidar.yaml -o out/sim_kaist
#   omnimapper run configs/kaist_lidar_imu_gnss_fixed_lag.yaml   # reads out/sim_kaist/kaist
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
      attach_clouds: false             # no map output: keep no keyframe clouds (flat memory)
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
  history: bounded                     # docs/config.md: retired poses keep their final estimate only

backend:
  mode: fixed_lag                      # docs/backend.md: marginalise poses older than the lag
  lag: 100                             # poses (10 s at the 10 Hz VRS GPS)
  window_size: 100                     # = lag: every pose is still optimised when marginalised

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/kaist_lidar_imu_gnss_fixed_lag
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}

logging:
  level: info
