# Subset of configs/kaist_lidar_imu_gnss.yaml for the docs/benchmarks.md comparison: wheel encoders + VRS GPS.
dataset:
  type: kaist                          # docs/plugins/kaist.md
  path: ../out/sim_kaist/kaist         # relative to this file; or --dataset
  params:
    sensors: [vrs_gps, encoder]
    vrs_fix_only: true                 # RTK fixed rows only

plugins:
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
  dir: omnimapper_output/kaist_encoders_gps
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}

logging:
  level: info
