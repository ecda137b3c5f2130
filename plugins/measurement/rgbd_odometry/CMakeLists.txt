omnimapper_add_plugin(rgbd_odometry SOURCES rgbd_odometry.cpp PUBLIC_DEPS omnimapper::core)
