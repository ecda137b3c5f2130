omnimapper_add_library(sim
  SOURCES
    world.cpp
    scenario.cpp
    ground_truth.cpp
    sim_config.cpp
    sensor_models.cpp
    simulator.cpp
    carmen_writer.cpp
    kaist_writer.cpp
    pcd_writer.cpp
    tum_rgbd_writer.cpp
    manhattan_graph.cpp
    odometry_drift.cpp
    from_ground_truth.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs)
