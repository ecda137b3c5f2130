# Planar wheel odometry alone: a keyframe trajectory by dead reckoning, one pose
# per second of odometry, anchored at a known start pose.
#   omnimapper run configs/odometry_2d.yaml
dataset:
  type: csv_log
  path: data/odometry_gps_2d
  params: {sensors: [odometry]}   # read only the odometry file

plugins:
  - type: odometry
    name: odom
    sensors: [odometry]
    params:
      pose_period: 1.0            # s: the plugin itself asks for a pose every second
      translation_sigma_per_metre: 0.05
      rotation_sigma_per_radian: 0.02

mapper:
  dimension: 2
  initial_pose: [2.0, -1.0, 0.5]  # x, y, theta of the first pose (the dataset's true start)
  anchor: {mode: prior}

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/odometry_2d
  plugins:
    - {type: trajectory, name: trajectory}
