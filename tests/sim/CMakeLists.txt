# tests for omnimapper::sim (the simulator)
omnimapper_add_test(sim_world_test SOURCES world_test.cpp LIBS omnimapper::sim LABELS unit)
omnimapper_add_test(sim_sensor_test SOURCES sensor_test.cpp LIBS omnimapper::sim LABELS unit)
# OpenCV here only to decode the written depth PNGs back.
omnimapper_add_test(sim_output_test SOURCES output_test.cpp
                    LIBS omnimapper::sim omnimapper::io opencv_core opencv_imgcodecs LABELS unit)
