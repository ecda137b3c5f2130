# The PCD-sequence layout of a simulated lidar run (omnimapper simulate): the
# pose log as odometry, one keyframe per second. (3D scan registration on the
# clouds comes with the 3D ICP plugin.)
#   omnimapper simulate --world campus --sensors lidar3d,odometry --seed 1 -o out/sim_campus
#   omnimapper run configs/sim_pcd_odometry.yaml        # reads out/sim_campus/pcd
#   omnimapper eval out/sim_campus/pcd/ground_truth.tum omnimapper_output/sim_pcd_odometry/trajectory.tum
dataset:
  type: pcd_sequence
  path: ../out/sim_campus/pcd         # relative to this file; or --dataset
  params: {poses: poses.txt}
plugins:
  - {type: odometry, name: odom, sensors: [pose], params: {pose_period: 1.0}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/sim_pcd_odometry
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
