dataset:
  type: csv_log
  path: data
  params: {sensors: [odometry]}
plugins:
  - type: odometry
    name: odom
    sensors: [odometry]
    params: {pose_period: 1.0}
mapper:
  dimension: 2
  anchor: {mode: prior}
clock:
  as_fast_as_possible: true
output:
  dir: out
  plugins:
    - {type: trajectory, name: trajectory}
