# Tests of the dataset reader plugins (issue 4). The unit tests write their own
# PNG / PCD fixtures with OpenCV and PCL; the dataset test reads ../shared/data.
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
