# Planar SLAM on Augmented ICL-NUIM livingroom1, frames 0-59 (issue 11, part B):
# rgbd_odometry keyframes, plane landmarks observed at those keyframes
# (Trevor et al. 2012) and virtual measurements between the planes
# (perpendicular / parallel / coplanar walls and floor).
#   omnimapper run configs/icl_rgbd_planes.yaml
# Writes trajectory.tum, ground_truth.tum and landmarks.json; the summary
# prints the ATE and the landmark count. docs/plugins/plane_landmarks.md.
dataset:
  type: redwood
  path: ../../shared/data/rgbd/icl_livingroom1_micro   # relative to this file; or --dataset
  params: {trajectory: livingroom1-traj.txt, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5}
plugins:
  # Listed first: its keyframe poses exist when plane_landmarks sees the frame.
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 6.0, keyframe_distance: 0.03, keyframe_angle_deg: 2}}
  - {type: plane_landmarks, name: planes, sensors: [rgbd], params: {keyframes_only: true, stride: 2, max_depth: 6.0, min_inliers: 2000}}
  - {type: plane_relations, name: relations, sensors: [rgbd], params: {angle_tolerance_deg: 5}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/icl_rgbd_planes
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: landmarks, name: landmarks}
