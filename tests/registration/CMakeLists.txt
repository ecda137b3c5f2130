# omnimapper::registration (docs/registration.md): unit tests on generated
# scenes and fixtures; the dataset test runs `omnimapper register` on the
# shared lidar pair.
omnimapper_add_test(registration_test SOURCES registration_test.cpp
                    LIBS omnimapper::registration LABELS unit)
omnimapper_add_test(registration_cloud_io_test SOURCES cloud_io_test.cpp
                    LIBS omnimapper::registration pcl_common pcl_io LABELS unit)
omnimapper_add_test(registration_dataset_test USES_CLI SOURCES registration_dataset_test.cpp
                    LIBS nlohmann_json::nlohmann_json Eigen3::Eigen LABELS dataset)
omnimapper_add_test(kitti_velodyne_reader_test SOURCES kitti_velodyne_reader_test.cpp
                    LIBS omnimapper::plugin_kitti_velodyne omnimapper::io LABELS unit)
omnimapper_add_test(kitti_velodyne_dataset_test SOURCES kitti_velodyne_dataset_test.cpp
                    LIBS omnimapper::plugin_kitti_velodyne omnimapper::registration LABELS dataset)
