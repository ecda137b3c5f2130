# Simulator settings for the 3D lidar loop (omnimapper simulate --config):
# every VLP-16 scan at 10 Hz (not the default 50 spread over the run), one
# lap of the 500 m campus loop: 93 s, 929 scans, about 310 MB each in kaist/
# and pcd/ (docs/simulator.md).
#   omnimapper simulate --world campus --sensors lidar3d,odometry --seed 1 \
#       --config configs/simulate_campus_lidar.yaml -o out/sim_campus_lidar
# then configs/sim_pcd_lidar.yaml (pcd/) or configs/sim_kaist_lidar.yaml (kaist/).
lidar3d:
  max_scans: 0
