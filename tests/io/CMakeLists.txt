# tests for omnimapper::io (and the pose-graph algorithms in core that the graph files feed)
omnimapper_add_test(graph_file_test SOURCES graph_file_test.cpp
                    LIBS omnimapper::io ZLIB::ZLIB BZip2::BZip2 LABELS unit)
omnimapper_add_test(atomic_file_test SOURCES atomic_file_test.cpp LIBS omnimapper::io LABELS unit)
omnimapper_add_test(pose_graph_init_test SOURCES pose_graph_init_test.cpp
                    LIBS omnimapper::io LABELS unit)
omnimapper_add_test(graph_dataset_test SOURCES graph_dataset_test.cpp
                    LIBS omnimapper::io LABELS dataset)
omnimapper_add_test(line_source_test SOURCES line_source_test.cpp
                    LIBS omnimapper::io ZLIB::ZLIB BZip2::BZip2 GTest::gmock LABELS unit)
omnimapper_add_test(config_format_test SOURCES config_format_test.cpp LIBS omnimapper::io LABELS unit)
