# tests for omnimapper::io (and the pose-graph algorithms in core that the graph files feed)
foreach(name atomic_file_test pose_graph_init_test)
  omnimapper_add_test(${name} SOURCES ${name}.cpp LIBS omnimapper::io LABELS unit)
endforeach()
omnimapper_add_test(graph_file_test SOURCES graph_file_test.cpp
                    LIBS omnimapper::io ZLIB::ZLIB BZip2::BZip2 GTest::gmock LABELS unit)
omnimapper_add_test(graph_dataset_test SOURCES graph_dataset_test.cpp
                    LIBS omnimapper::io LABELS dataset)
omnimapper_add_test(line_source_test SOURCES line_source_test.cpp
                    LIBS omnimapper::io ZLIB::ZLIB BZip2::BZip2 GTest::gmock LABELS unit)
omnimapper_add_test(config_format_test SOURCES config_format_test.cpp LIBS omnimapper::io LABELS unit)
