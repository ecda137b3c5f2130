# RGB-D odometry + loop closure + plane landmarks on 7-Scenes RedKitchen, frames 0-59 (real
# Kinect, ../shared/data), with a TSDF mesh and a coloured cloud map:
#   omnimapper run configs/7scenes_rgbd.yaml
# Writes OUT/trajectory.tum, OUT/ground_truth.tum, OUT/landmarks.json (the
# plane landmarks), OUT/mesh.ply, OUT/map.ply.
# The loop-closure frames (250/260/270 + 950/960/970) have their own config:
#   configs/7scenes_loop_frames.yaml (depth-only odometry for its 10-frame steps).
dataset:
  type: seven_scenes
  path: ../../shared/data/rgbd/7scenes_redkitchen_0_59   # relative to this file; data/ is found
  params: {}                                   # camera-intrinsics.txt: 585, 585, 320, 240
plugins:
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 4.0, keyframe_distance: 0.03, keyframe_angle_deg: 2, loop_closure: true, attach_keyframes: true}}
  - {type: plane_landmarks, name: planes, sensors: [rgbd], params: {keyframes_only: true, stride: 2, max_depth: 4.0}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/7scenes_rgbd
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: landmarks, name: landmarks}
    - {type: tsdf_mesh, name: mesh, params: {voxel: 0.01, truncation: 0.04, max_depth: 4.0}}
    - {type: pointcloud_map, name: map, params: {formats: [ply], voxel: 0.01, rgbd_max_depth: 4.0}}
