# Unit tests of the mapper core: trajectory management, splicing, the data
# layer, clocks, plugin registry and the high-level graph. FakeBackend
# (fake_backend.h) is a dense Gauss-Newton test double; tests that compare
# against the real solver link omnimapper::backend.
foreach(name
    mapper_test
    mapper_stress_test
    sensor_frames_test
    high_level_graph_test
    data_batch_test
    dataset_reader_test
    clock_test
    plugin_registry_test)
  omnimapper_add_test(${name} SOURCES ${name}.cpp LIBS omnimapper::core LABELS unit)
endforeach()
omnimapper_add_test(pose_splicing_test SOURCES pose_splicing_test.cpp
                    LIBS omnimapper::core omnimapper::backend LABELS unit)
omnimapper_add_test(param_schema_test SOURCES param_schema_test.cpp
                    LIBS omnimapper::core GTest::gmock LABELS unit)
# Bounded history (issue 15): fixed-lag runs retire the marginalised past.
omnimapper_add_test(bounded_history_test SOURCES bounded_history_test.cpp
                    LIBS omnimapper::core omnimapper::backend GTest::gmock LABELS unit)
# Soak (issues 14, 15): CPU per pose of a 20 000-pose fixed-lag run within
# 1.5x of a 1000-pose run's, and flat memory; OMNIMAPPER_SOAK_POSES sets the
# long run's length. Label `slow`.
omnimapper_add_test(fixed_lag_soak_test SOURCES fixed_lag_soak_test.cpp
                    LIBS omnimapper::core omnimapper::backend LABELS slow)
omnimapper_add_test(merged_dataset_reader_test SOURCES merged_dataset_reader_test.cpp
                    LIBS omnimapper::core GTest::gmock LABELS unit)
