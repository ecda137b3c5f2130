# 2D laser SLAM on a simulated CARMEN log (omnimapper simulate):
#   omnimapper simulate --world office --sensors laser2d,odometry --seed 1 -o out/sim
#   omnimapper run configs/sim_laser_2d.yaml            # reads out/sim/carmen/sim.log
#   omnimapper eval out/sim/carmen/ground_truth.tum omnimapper_output/sim_laser_2d/trajectory.tum
dataset:
  type: carmen
  path: ../out/sim/carmen/sim.log     # relative to this file; or --dataset
  params: {sensors: "flaser,flaser_odom"}
plugins:
  - {type: odometry, name: odom, sensors: [flaser_odom],
     params: {translation_sigma_per_metre: 0.1, rotation_sigma_per_radian: 0.05, rotation_sigma_per_metre: 0.02}}
  - {type: scan_matcher_2d, name: laser, sensors: [flaser], params: {max_range: 30.0}}
mapper: {dimension: 2}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/sim_laser_2d
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: occupancy_grid, name: grid}
    - {type: graph, name: graph}
