# Tests of the dataset reader plugins (issue 4). The unit tests write their own
# fixtures (PNG / PCD with OpenCV and PCL, synthetic KAIST layouts, small
# graphs); the dataset tests read ../shared/data (skipped when absent).
omnimapper_add_test(tum_rgbd_reader_test SOURCES tum_rgbd_reader_test.cpp
                    LIBS omnimapper::plugin_tum_rgbd opencv_core opencv_imgcodecs GTest::gmock
                    LABELS unit)
omnimapper_add_test(pcd_sequence_reader_test SOURCES pcd_sequence_reader_test.cpp
                    LIBS omnimapper::plugin_pcd_sequence pcl_common pcl_io GTest::gmock
                    LABELS unit)
omnimapper_add_test(dataset_readers_dataset_test SOURCES dataset_readers_dataset_test.cpp
                    LIBS omnimapper::plugin_tum_rgbd omnimapper::plugin_pcd_sequence opencv_core
                         opencv_imgcodecs pcl_common pcl_io GTest::gmock
                    LABELS dataset)
omnimapper_add_test(kaist_reader_test SOURCES kaist_reader_test.cpp
                    LIBS omnimapper::plugin_kaist omnimapper::plugin_odometry omnimapper::io
                         GTest::gmock
                    LABELS unit)
omnimapper_add_test(kaist_dataset_test SOURCES kaist_dataset_test.cpp
                    LIBS omnimapper::plugin_kaist omnimapper::io GTest::gmock LABELS dataset)
omnimapper_add_test(g2o_graph_test SOURCES g2o_graph_test.cpp
                    LIBS omnimapper::plugin_g2o_graph omnimapper::runner omnimapper::plugins
                         omnimapper::backend omnimapper::io GTest::gmock
                    LABELS unit)
omnimapper_add_test(g2o_graph_dataset_test SOURCES g2o_graph_dataset_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::backend omnimapper::io
                         GTest::gmock
                    LABELS dataset)
omnimapper_add_test(carmen_reader_test SOURCES carmen_reader_test.cpp
                    LIBS omnimapper::plugin_carmen omnimapper::io ZLIB::ZLIB BZip2::BZip2 GTest::gmock
                    LABELS unit)
omnimapper_add_test(carmen_dataset_test SOURCES carmen_dataset_test.cpp
                    LIBS omnimapper::plugin_carmen GTest::gmock LABELS dataset)
omnimapper_add_test(euroc_reader_test SOURCES euroc_reader_test.cpp
                    LIBS omnimapper::plugin_euroc omnimapper::io GTest::gmock LABELS unit)
omnimapper_add_test(euroc_imu_dataset_test USES_SOURCE_TREE SOURCES euroc_imu_dataset_test.cpp
                    LIBS omnimapper::plugin_euroc omnimapper::plugin_imu_preintegration
                         omnimapper::io GTest::gmock LABELS dataset)
omnimapper_add_test(stream_index_test SOURCES stream_index_test.cpp
                    LIBS omnimapper::core LABELS unit)
omnimapper_add_test(rgbd_folder_readers_test SOURCES rgbd_folder_readers_test.cpp
                    LIBS omnimapper::plugin_seven_scenes omnimapper::plugin_redwood opencv_core
                         opencv_imgcodecs GTest::gmock
                    LABELS unit)
omnimapper_add_test(rgbd_odometry_real_dataset_test USES_SOURCE_TREE
                    SOURCES rgbd_odometry_real_dataset_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::plugin_seven_scenes
                         omnimapper::plugin_redwood omnimapper::eval omnimapper::io GTest::gmock
                    LABELS dataset)
omnimapper_add_test(rgbd_mapping_dataset_test USES_SOURCE_TREE
                    SOURCES rgbd_mapping_dataset_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::plugin_seven_scenes
                         omnimapper::eval omnimapper::io GTest::gmock
                    LABELS dataset)
omnimapper_add_test(rgbd_bad_input_test SOURCES rgbd_bad_input_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::io opencv_core
                         opencv_imgcodecs opencv_imgproc GTest::gmock
                    LABELS unit)
# plane_landmarks on ICL-NUIM and PCL's table scene (issue 11, part B).
omnimapper_add_test(plane_landmarks_dataset_test USES_SOURCE_TREE
                    SOURCES plane_landmarks_dataset_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::plugin_plane_landmarks
                         omnimapper::plugin_pcd_sequence omnimapper::plugin_redwood omnimapper::eval
                         omnimapper::io GTest::gmock
                    LABELS dataset)
