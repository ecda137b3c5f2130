# RGB-D odometry on 7-Scenes RedKitchen, frames 0-59 (real Kinect, ../shared/data):
#   omnimapper run configs/7scenes_rgbd.yaml
dataset:
  type: seven_scenes
  path: ../../shared/data/rgbd/7scenes_redkitchen_0_59   # relative to this file; data/ is found
  params: {}                                   # camera-intrinsics.txt: 585, 585, 320, 240
plugins:
  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 4, max_depth: 4.0, keyframe_distance: 0.03, keyframe_angle_deg: 2}}
mapper: {dimension: 3}
backend: {mode: sliding}
clock: {as_fast_as_possible: true}
output:
  dir: omnimapper_output/7scenes_rgbd
  plugins:
    - {type: trajectory, name: trajectory, params: {formats: [tum]}}
