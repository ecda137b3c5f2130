# RGB-D odometry + loop closure + plane landmarks on Augmented ICL-NUIM livingroom1, frames 0-59
# (../shared/data, rendered, noise-free depth), with a TSDF mesh and a
# coloured cloud map at the optimised keyframe poses:
#   omnimapper run configs/icl_rgbd.yaml
# Writes OUT/trajectory.tum, OUT/ground_truth.tum, OUT/landmarks.json (the
# plane landmarks), OUT/mesh.ply, OUT/map.ply.
# (60 frames span 2 s: shorter than loop_min_time_gap, so no loop is searched
# for here; the stage is on so that longer ICL runs use it.)
dataset:
  type: redwood
  path: ../../shared/data/rgbd/icl_livingroom1_micro   # relative to this file; or --dataset
  # The ground truth (Redwood .log layout); the folder also holds Open3D's estimate (.log).
  params: {trajectory: livingroom1-traj.txt, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5}
plugins:
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 6.0, keyframe_distance: 0.03, keyframe_angle_deg: 2, loop_closure: true, attach_keyframes: true}}
  - {type: plane_landmarks, name: planes, sensors: [rgbd], params: {keyframes_only: true, stride: 2, max_depth: 6.0, min_inliers: 2000}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/icl_rgbd
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: landmarks, name: landmarks}
    - {type: tsdf_mesh, name: mesh, params: {voxel: 0.01, truncation: 0.04, max_depth: 6.0}}
    - {type: pointcloud_map, name: map, params: {formats: [ply], voxel: 0.01, rgbd_max_depth: 6.0}}
