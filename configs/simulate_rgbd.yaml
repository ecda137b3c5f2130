# Simulator settings for a quick RGB-D sequence (omnimapper simulate --config):
# 320 x 240 at 10 Hz, the first 30 s of the office loop (corridor, a turn, a room).
#   omnimapper simulate --world office --sensors rgbd --seed 1 --config configs/simulate_rgbd.yaml -o out/sim_rgbd
rgbd:
  width: 320
  height: 240
  rate_hz: 10
  max_frames: 300
