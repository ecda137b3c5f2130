# 2D laser SLAM on a CARMEN log: odometry + point-to-line scan matching with
# loop closure, occupancy grid output (issue 5).
#   omnimapper perturb-odometry ../shared/data/laser2d/radish_corrected/intel-corrected.log.gz \
#       -o intel-perturbed.log --seed 1
#   omnimapper run configs/laser_2d.yaml --dataset intel-perturbed.log
#   omnimapper eval --order reorder ../shared/data/laser2d/radish_corrected/intel-corrected.log.gz \
#       omnimapper_output/laser_2d/trajectory.tum
# Without --dataset it maps the corrected Intel log itself (whose odometry fields are already the
# corrected poses). Every key is documented in docs/config.md; the plugins in docs/plugins/.
dataset:
  type: carmen                  # docs/plugins/carmen.md
  path: ../../shared/data/laser2d/radish_corrected/intel-corrected.log.gz   # relative to this file
  error_policy: reorder         # the Intel log has 4 scans out of time order
  params: {sensors: "flaser,flaser_odom"}

plugins:
  - type: odometry              # the odometry stored in each scan line
    name: odom
    sensors: [flaser_odom]
    params:
      translation_sigma_per_metre: 0.1
      rotation_sigma_per_radian: 0.05
      rotation_sigma_per_metre: 0.02
  - type: scan_matcher_2d       # docs/plugins/scan_matcher_2d.md
    name: laser
    sensors: [flaser]
    params:
      max_range: 30.0
      keyframe_distance: 0.3
      keyframe_angle_deg: 10.0
      loop_closure: true

mapper:
  dimension: 2

backend:
  mode: sliding                 # re-linearise the active part; a full batch solve at the end

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/laser_2d
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: occupancy_grid, name: grid, params: {resolution: 0.05, formats: [pgm, png]}}
    - {type: graph, name: graph}

logging:
  level: info
