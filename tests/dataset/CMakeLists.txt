# Dataset readers: unit tests on synthetic fixtures the tests write, and
# dataset tests on ../shared/data (skipped when the data is absent).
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
