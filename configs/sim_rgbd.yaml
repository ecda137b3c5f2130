# RGB-D odometry (depth point-to-plane + photometric) on a simulated TUM RGB-D
# sequence (omnimapper simulate):
#   omnimapper simulate --world office --sensors rgbd --seed 1 --config configs/simulate_rgbd.yaml -o out/sim_rgbd
#   omnimapper run configs/sim_rgbd.yaml                # reads out/sim_rgbd/tum_rgbd
#   omnimapper eval out/sim_rgbd/tum_rgbd/groundtruth.txt omnimapper_output/sim_rgbd/trajectory.tum
dataset:
  type: tum_rgbd
  path: ../out/sim_rgbd/tum_rgbd      # relative to this file; or --dataset
  # The simulator's camera at 320 x 240 (TUM freiburg1 scaled; see camera.yaml in the folder).
  # For a real TUM sequence use {camera: freiburg1} (or 2, 3) instead.
  params: {fx: 258.65, fy: 258.25, cx: 159.3, cy: 127.65}
plugins:
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 12.0}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/sim_rgbd
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
