# omnimapper::registration (docs/registration.md): unit tests on generated
# scenes and fixtures; the dataset test runs `omnimapper register` on the
# shared lidar pair.
omnimapper_add_test(registration_test SOURCES registration_test.cpp
                    LIBS omnimapper::registration LABELS unit)
omnimapper_add_test(registration_cloud_io_test SOURCES cloud_io_test.cpp
                    LIBS omnimapper::registration pcl_common pcl_io LABELS unit)
