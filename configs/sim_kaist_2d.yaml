# Wheel encoders + GPS on a simulated KAIST Urban layout (omnimapper simulate):
#   omnimapper simulate --world office --sensors odometry,gps --seed 1 -o out/sim
#   omnimapper run configs/sim_kaist_2d.yaml            # reads out/sim/kaist
#   omnimapper eval out/sim/kaist/ground_truth.tum omnimapper_output/sim_kaist_2d/trajectory.tum
dataset:
  type: kaist
  path: ../out/sim/kaist              # relative to this file; or --dataset
  params: {sensors: "encoder,gps"}
plugins:
  - {type: odometry, name: wheels, sensors: [encoder], params: {pose_period: 0.5}}
  - {type: gps, name: gps, sensors: [gps], params: {sigma: 1.5}}
mapper: {dimension: 2, anchor: {mode: none}}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/sim_kaist_2d
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
