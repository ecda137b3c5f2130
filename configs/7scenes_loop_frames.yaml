# RGB-D loop closure on 7-Scenes RedKitchen frames 250/260/270 and, 700 frames
# (22.7 s) later, 950/960/970 -- the same place seen again (../shared/data):
#   omnimapper run configs/7scenes_loop_frames.yaml
# rgbd_odometry loses tracking across the gap (max_frame_gap); the loop-closure
# stage joins the groups (ORB + PnP RANSAC + dense alignment). With
# loop_closure: false the run summary reports the second group as not
# connected ("tracking lost: 3 of 6 poses ...").
# Depth-only odometry (photometric_sigma: 0): the frames are 10 apart (0.33 s,
# 6-10 cm and 2-4 deg per step), beyond the basin of the photometric term with
# 7-Scenes' unregistered colour -- with it the 250 -> 260 step converges to
# almost no motion (63 mm error); depth-only it is 4.5 mm (docs/benchmarks.md).
dataset:
  type: seven_scenes
  path: ../../shared/data/rgbd/7scenes_redkitchen_loop_frames   # relative to this file; data/ is found
  params: {}                                   # camera-intrinsics.txt: 585, 585, 320, 240
plugins:
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 4.0, keyframe_distance: 0.03, keyframe_angle_deg: 2, photometric_sigma: 0, loop_closure: true, attach_keyframes: true}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/7scenes_loop_frames
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
    - {type: tsdf_mesh, name: mesh, params: {voxel: 0.01, truncation: 0.04, max_depth: 4.0}}
    - {type: pointcloud_map, name: map, params: {formats: [ply], voxel: 0.01, rgbd_max_depth: 4.0}}
