# tests for omnimapper::sim (the simulator)
# manhattan_graph and odometry_drift: the generate-graph and perturb-odometry models,
# pinned to their earlier output. Targets are named sim_<file>.
foreach(name world_test sensor_test manhattan_graph_test odometry_drift_test)
  omnimapper_add_test(sim_${name} SOURCES ${name}.cpp LIBS omnimapper::sim LABELS unit)
endforeach()
# OpenCV here only to decode the written depth PNGs back.
omnimapper_add_test(sim_output_test SOURCES output_test.cpp
                    LIBS omnimapper::sim omnimapper::io opencv_core opencv_imgcodecs LABELS unit)
# Runs the real binary; its path comes from the build, not the working directory.
omnimapper_add_test(simulate_cli_test USES_CLI SOURCES simulate_cli_test.cpp
                    LIBS omnimapper::io LABELS unit)
omnimapper_add_test(sim_from_ground_truth_test SOURCES from_ground_truth_test.cpp
                    LIBS omnimapper::sim omnimapper::io GTest::gmock LABELS unit)
