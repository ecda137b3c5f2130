# Tests of omnimapper::backend (the Ceres backend).
# Unit tests generate their graphs with fixed seeds (synthetic_graph.h); the dataset test
# runs batch mode over ../shared/data/posegraph and skips when the folder is missing.
omnimapper_add_test(ceres_backend_test SOURCES ceres_backend_test.cpp
                    LIBS omnimapper::backend omnimapper::io LABELS unit)
omnimapper_add_test(fixed_lag_test SOURCES fixed_lag_test.cpp
                    LIBS omnimapper::backend omnimapper::io LABELS unit)
omnimapper_add_test(posegraph_dataset_test SOURCES posegraph_dataset_test.cpp
                    LIBS omnimapper::backend omnimapper::io LABELS dataset)
omnimapper_add_test(imu_graph_test SOURCES imu_graph_test.cpp LIBS omnimapper::backend LABELS unit)
