# Long runs at constant cost: wheel encoders + GPS on the simulated campus,
# fixed-lag backend (lag 50 poses, window 10), a pose every 0.2 s.
# With backend.mode fixed_lag the mapper's history is bounded (mapper.history:
# auto): retired poses keep only their final estimate, so the cost of a commit
# and the memory do not grow with the run (docs/benchmarks.md, "Long fixed-lag runs").
#   omnimapper simulate --world campus --sensors odometry,gps --duration 1000 --seed 1 -o out/sim
#   omnimapper run configs/sim_kaist_2d_fixed_lag.yaml
#   omnimapper eval out/sim/kaist/ground_truth.tum omnimapper_output/sim_kaist_2d_fixed_lag/trajectory.tum
dataset:
  type: kaist
  path: ../out/sim/kaist              # relative to this file; or --dataset
  params: {sensors: "encoder,gps"}
plugins:
  - {type: odometry, name: wheels, sensors: [encoder], params: {pose_period: 0.2}}
  - {type: gps, name: gps, sensors: [gps], params: {sigma: 1.5}}
mapper: {dimension: 2, anchor: {mode: none}}
backend: {mode: fixed_lag, lag: 50, window_size: 10}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/sim_kaist_2d_fixed_lag
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
