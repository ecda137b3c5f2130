# Tests of omnimapper::backend (the Ceres backend).
# Unit tests generate their graphs with fixed seeds (synthetic_graph.h); the dataset test
# runs batch mode over ../shared/data/posegraph and skips when the folder is missing.
foreach(name ceres_backend_test fixed_lag_test sparse_lm_test)
  omnimapper_add_test(${name} SOURCES ${name}.cpp LIBS omnimapper::backend omnimapper::io LABELS unit)
endforeach()
omnimapper_add_test(posegraph_dataset_test SOURCES posegraph_dataset_test.cpp
                    LIBS omnimapper::backend omnimapper::io omnimapper::runner LABELS dataset)
omnimapper_add_test(imu_graph_test SOURCES imu_graph_test.cpp LIBS omnimapper::backend LABELS unit)
# Plane3 landmarks and virtual measurements through the Ceres backend (issue 11, part B).
omnimapper_add_test(plane_graph_test SOURCES plane_graph_test.cpp LIBS omnimapper::backend LABELS unit)
