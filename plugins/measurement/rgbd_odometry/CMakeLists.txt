# rgbd_odometry with its loop-closure stage; OpenCV (ORB, PnP) only in
# rgbd_loop_closure.cpp.
omnimapper_add_plugin(rgbd_odometry SOURCES rgbd_odometry.cpp rgbd_loop_closure.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS opencv_core opencv_features2d opencv_calib3d)
