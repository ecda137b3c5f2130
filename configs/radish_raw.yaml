# 2D laser SLAM on a raw Radish CARMEN log (issue 13): the uncorrected odometry
# stored in each FLASER line + point-to-line scan-to-submap matching with
# verified loop closure; a pose at every scan (trajectory every_measurement), so
# the published relations (Kuemmerle et al. 2009) evaluate the estimate itself.
#   omnimapper run configs/radish_raw.yaml                       # raw ACES (the default path)
#   omnimapper eval ../shared/data/laser2d/radish_raw/aces.relations \
#       omnimapper_output/radish_raw/trajectory.tum --interpolate
#   omnimapper run configs/radish_raw.yaml --dataset ../shared/data/laser2d/radish_raw/intel.clf.bz2
# The reader stamps scans with the ipc timestamp (the relations' clock). The bzip2 logs are
# read as they are. odometry_repeats: drop leaves out odometry readings the logger repeated while
# none arrived (raw MIT CSAIL: 3 runs of 4 scans in fast turns; 3.09 m ATE with them, 0.136 m
# without; a robot at rest keeps its repeats). Every key is documented in docs/config.md; the plugins in docs/plugins/.
dataset:
  type: carmen                  # docs/plugins/carmen.md
  path: ../../shared/data/laser2d/radish_raw/aces.clf.bz2   # relative to this file
  error_policy: reorder         # raw Intel has scans out of time order
  params: {sensors: "flaser,flaser_odom", stamp: ipc, odometry_repeats: drop}

plugins:
  - type: odometry              # the raw odometry stored in each scan line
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
      loop_thread: false        # deterministic: with the worker thread the loops found depend on
                                # timing, and raw ACES then varies from 0.05 to 0.2 m (one core
                                # does the same work either way)
      # One setting for raw ACES, Intel and CSAIL (issue 13 in docs/benchmarks.md): every loop
      # factor gets 4 cm of sigma on top of its ICP covariance (a few mm), so two loops that
      # disagree by decimetres share the error instead of squeezing the corridor between them
      # (ACES: 0.0496 -> 0.0460 m), and a Cauchy kernel at 2 sigma (8 cm) stops the false
      # matches of Intel's small rooms (without a kernel: 11.8 m ATE) while letting ACES's
      # loops pull (with the mm sigma alone that kernel took ACES to 0.082 m). Wide loops keep
      # no kernel (loop_wide_kernel): they correct metres.
      loop_kernel: "cauchy:2"
      loop_min_sigma_xy: 0.04
      # Raw ACES returns to places after 800 s with 6-8 m of drift, beyond the 1.5 m loop window:
      # keyframes that close nothing also try, 1 in 4, an 8 m window at 0.1 m cells, accepted
      # from score 0.75 and only when a second such match agrees within 0.1 m / 3 deg.
      loop_wide_linear_window: 8.0
      loop_min_score_wide: 0.75
      loop_wide_consistency_xy: 0.1

mapper:
  dimension: 2

backend:
  mode: sliding                 # re-linearise the active part; a full batch solve at the end

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/radish_raw
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum], every_measurement: true}}
    - {type: occupancy_grid, name: grid, params: {resolution: 0.05, formats: [png]}}
