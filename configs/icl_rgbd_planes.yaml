# Planar SLAM on Augmented ICL-NUIM livingroom1, frames 0-59 (issue 11):
# rgbd_odometry keyframes with RGB-D loop closure, plane landmarks observed at
# those keyframes (Trevor et al. 2012), virtual measurements between the planes
# (perpendicular / parallel / coplanar walls and floor), a TSDF mesh and a
# coloured cloud map at the optimised keyframe poses.
#   omnimapper run configs/icl_rgbd_planes.yaml
# Writes trajectory.tum, ground_truth.tum, landmarks.json, mesh.ply and map.ply;
# the summary prints the ATE and the landmark count. docs/plugins/plane_landmarks.md.
# (60 frames span 2 s, shorter than loop_min_time_gap: no loop is searched for
# here; the stage is on so that longer ICL runs use it.)
dataset:
  type: redwood
  path: ../../shared/data/rgbd/icl_livingroom1_micro   # relative to this file; or --dataset
  params: {trajectory: livingroom1-traj.txt, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5}
plugins:
  # Listed first: its keyframe poses exist when plane_landmarks sees the frame.
  # Every frame is a keyframe (distance and angle 0) so that the planes are
  # observed on all 60 frames: the side wall beside the window is in view only
  # in frames 0-17, at the left image border, where the 0.03 m / 2 deg
  # keyframes gave 9 poses (docs/benchmarks.md, planes section).
  # Planes: segments down to 800 points of the 320 x 240 cloud (that wall's
  # strip), and at most 3 mm RMS: the rendered depth is noise-free (a flat
  # segment fits to 0.3 mm), a larger RMS is not one flat surface, and such
  # segments cost ATE (7-17 mm with min_inliers 800 alone).
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 6.0, keyframe_distance: 0.0, keyframe_angle_deg: 0, loop_closure: true, attach_keyframes: true}}
  - {type: plane_landmarks, name: planes, sensors: [rgbd], params: {keyframes_only: true, stride: 2, max_depth: 6.0, min_inliers: 800, max_planes: 15, max_rms: 0.003}}
  - {type: plane_relations, name: relations, sensors: [rgbd], params: {angle_tolerance_deg: 5}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/icl_rgbd_planes
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: landmarks, name: landmarks}
    - {type: tsdf_mesh, name: mesh, params: {voxel: 0.01, truncation: 0.04, max_depth: 6.0}}
    - {type: pointcloud_map, name: map, params: {formats: [ply], voxel: 0.01, rgbd_max_depth: 6.0}}
