# tests for omnimapper::sim (the simulator)
omnimapper_add_test(sim_world_test SOURCES world_test.cpp LIBS omnimapper::sim LABELS unit)
omnimapper_add_test(sim_sensor_test SOURCES sensor_test.cpp LIBS omnimapper::sim LABELS unit)
# The generate-graph and perturb-odometry models, pinned to their earlier output.
omnimapper_add_test(sim_manhattan_graph_test SOURCES manhattan_graph_test.cpp
                    LIBS omnimapper::sim LABELS unit)
omnimapper_add_test(sim_odometry_drift_test SOURCES odometry_drift_test.cpp
                    LIBS omnimapper::sim LABELS unit)
# OpenCV here only to decode the written depth PNGs back.
omnimapper_add_test(sim_output_test SOURCES output_test.cpp
                    LIBS omnimapper::sim omnimapper::io opencv_core opencv_imgcodecs LABELS unit)
if(TARGET omnimapper)
  # Runs the real binary; its path comes from the build, not the working directory.
  omnimapper_add_test(simulate_cli_test SOURCES simulate_cli_test.cpp LIBS omnimapper::io LABELS unit)
  target_compile_definitions(simulate_cli_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>"
                             OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(simulate_cli_test omnimapper)
endif()
