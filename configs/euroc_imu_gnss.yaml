# Real EuRoC V1_02 IMU (ADIS16448, 200 Hz, 40 s) fused with 1 Hz GNSS-like
# fixes derived from its ground truth (sigma 0.5 m, seed 1): issue 12's
# inertial + GNSS experiment. docs/imu.md has the numbers and the noise choice.
#   D=../shared/data/imu/euroc_v102_imu_gt_40s
#   omnimapper simulate --from-ground-truth $D/mav0/gt0/data.csv --sensors gnss \
#       --seed 1 --gnss-rate 1 --gnss-sigma 0.5 --duration 38.9 -o out/euroc_gnss
#   omnimapper run configs/euroc_imu_gnss.yaml --dataset $D --dataset out/euroc_gnss
# The GNSS stops with the IMU (63.9 s; the ground truth starts 1 s after the
# IMU and runs 83 s), hence --duration 38.9. The run prints ATE against the
# EuRoC ground truth (the first dataset's).
datasets:
  - type: euroc                      # docs/imu.md: sensor `imu`
    path: ../../shared/data/imu/euroc_v102_imu_gt_40s   # relative to this file; or --dataset
  - type: csv_log                    # docs/plugins/csv_log.md: gnss.csv (t_ns,x,y,z,sigma)
    path: ../out/euroc_gnss

plugins:
  - type: imu_preintegration         # docs/plugins/imu_preintegration.md
    name: imu
    sensors: [imu]
    params:
      # Datasheet densities (the defaults) with the white noise inflated 10x:
      # with the datasheet alone the ImuFactor's mean chi2 at the ground-truth
      # states is ~800 per 9-dim factor, because the ground truth's own error
      # (~3 cm/s in velocity over 0.5 s) dwarfs the ADIS16448's 1.4 mm/s.
      # 10x brings it to the bar (tests/dataset/euroc_imu_dataset_test.cpp).
      # A grid over this, the two random walks, pose_period and the priors
      # found nothing better over GNSS seeds 1-8 (docs/imu.md, "What else
      # was tried"; scripts/euroc_imu_gnss_study.py).
      noise_inflation: 10
      initial_state: ground_truth    # pose, velocity and biases at the first pose
      ground_truth: ../shared/data/imu/euroc_v102_imu_gt_40s/mav0/gt0/data.csv  # cwd-relative
      # Prior sigmas of the first cluster at the ground truth, sized to what
      # the ground truth is worth against this IMU (docs/imu.md, "EuRoC IMU +
      # 1 Hz GNSS"): Vicon position ~mm; velocity 3 cm/s (its median misfit
      # over 0.5 s); accelerometer bias 0.03 m/s^2 (the offset a fit of the
      # IMU to the ground-truth positions leaves); rotation 2 deg, because the
      # ground-truth orientation is ~1.8 deg off in yaw from the one the IMU
      # and the positions agree on. The gyro bias prior stays loose so the
      # estimated bias is the data's, not the prior's.
      initial_position_sigma: 0.01   # m
      initial_rotation_sigma: 0.035  # rad
      initial_gyro_bias_sigma: 0.01  # rad/s
      initial_accel_bias_sigma: 0.03 # m/s^2
      initial_velocity_sigma: 0.03   # m/s
  - type: gps                        # docs/plugins/gps.md: the fixes' own sigma column
    name: gnss
    sensors: [gnss]

mapper:
  dimension: 3
  anchor: {mode: none}               # the GNSS fixes the map; the IMU sets the first pose
  max_source_wait: 2.0

backend:
  mode: batch

clock:
  as_fast_as_possible: true

output:
  dir: omnimapper_output/euroc_imu_gnss
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}

logging:
  level: info
