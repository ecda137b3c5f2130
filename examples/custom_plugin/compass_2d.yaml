# Odometry + a compass (the example's own plugin): the compass removes the
# odometry's heading drift. Run: omnimapper_custom_plugin compass_2d.yaml
dataset:
  type: csv_log
  path: data            # relative to this file
sensors:
  - {id: odometry, frame: wheel_odom}
  - {id: compass, frame: compass}
plugins:
  - type: odometry
    name: odom
    sensors: [odometry]
    params:
      translation_sigma_per_metre: 0.05
      rotation_sigma_per_radian: 0.02
      rotation_sigma_per_metre: 0.01
      rotation_sigma_per_second: 0.005
  - type: compass       # registered by this program, not by OmniMapper
    name: compass
    sensors: [compass]
    params: {sigma: 0.05}
mapper:
  dimension: 2
  initial_pose: [2.0, -1.0, 0.5]
backend: {mode: batch}
clock: {as_fast_as_possible: true}
output:
  dir: custom_plugin_output
  plugins:
    - {type: trajectory, name: trajectory}
    - {type: graph, name: graph, params: {formats: [json]}}
logging: {level: warn}
