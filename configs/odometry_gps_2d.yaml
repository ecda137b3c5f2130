# Planar wheel odometry fused with GPS fixes (issue 3's end-to-end scenario).
#   omnimapper run configs/odometry_gps_2d.yaml
# Writes omnimapper_output/odometry_gps_2d/{trajectory.tum, graph.g2o, graph.dot, graph.json}.
# Every key is documented in docs/config.md; the plugins in docs/plugins/.
dataset:
  type: csv_log                 # one <sensor>.csv per sensor (docs/plugins/csv_log.md)
  path: data/odometry_gps_2d    # relative to this file
  mode: stream                  # or: window, with start/end in dataset seconds
  error_policy: fail            # malformed / unsorted lines: fail | skip | reorder

sensors:
  - {id: odometry, frame: wheel_odom}
  - {id: gps, frame: gps_antenna, extrinsic: [0.0, 0.0, 0.0]}   # T_base_sensor [x, y, theta]

plugins:
  - type: odometry              # continuous pose source (docs/plugins/odometry.md)
    name: odom
    sensors: [odometry]
    params:
      translation_sigma_per_metre: 0.05   # m after 1 m
      rotation_sigma_per_radian: 0.02     # rad after 1 rad turned
      rotation_sigma_per_metre: 0.01      # rad after 1 m
      rotation_sigma_per_second: 0.005    # rad after 1 s
  - type: gps                   # absolute positions (docs/plugins/gps.md)
    name: gps
    sensors: [gps]
    params:
      sigma: 0.5                # m, per axis

mapper:
  dimension: 2
  anchor: {mode: none}          # the GPS fixes the map in the world frame
  null_motion: {sigma_translation: 1.0, sigma_rotation: 1.0}

backend:
  mode: batch

clock:
  as_fast_as_possible: true     # offline; set rate: 1.0 (and false here) to replay in real time

output:
  dir: omnimapper_output/odometry_gps_2d   # relative to the working directory
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum, kitti]}}
    - {type: graph, name: graph}

logging:
  level: info
