# Depth odometry (projective point-to-plane ICP) on a simulated TUM RGB-D
# sequence (omnimapper simulate):
#   omnimapper simulate --world office --sensors rgbd --seed 1 -o out/sim_rgbd
#   omnimapper run configs/sim_rgbd.yaml                # reads out/sim_rgbd/tum_rgbd
#   omnimapper eval out/sim_rgbd/tum_rgbd/groundtruth.txt omnimapper_output/sim_rgbd/trajectory.tum
dataset:
  type: tum_rgbd
  path: ../out/sim_rgbd/tum_rgbd      # relative to this file; or --dataset
  params: {camera: freiburg1}         # the simulator's intrinsics (see camera.yaml there)
plugins:
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/sim_rgbd
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
