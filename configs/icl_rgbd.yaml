# RGB-D odometry on Augmented ICL-NUIM livingroom1, frames 0-59 (../shared/data,
# rendered, noise-free depth):
#   omnimapper run configs/icl_rgbd.yaml
#   omnimapper eval ../shared/data/rgbd/icl_livingroom1_micro/ground_truth.tum ...  (see docs/plugins/redwood.md)
dataset:
  type: redwood
  path: ../../shared/data/rgbd/icl_livingroom1_micro   # relative to this file; or --dataset
  # The ground truth (Redwood .log layout); the folder also holds Open3D's estimate (.log).
  params: {trajectory: livingroom1-traj.txt, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5}
plugins:
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 6.0, keyframe_distance: 0.03, keyframe_angle_deg: 2}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/icl_rgbd
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
