add_executable(omnimapper
  main.cpp
  cli_common.cpp
  optimize_command.cpp
  eval_command.cpp
  generate_graph_command.cpp)
target_link_libraries(omnimapper PRIVATE omnimapper::core omnimapper::backend omnimapper::io CLI11::CLI11)
omnimapper_set_warnings(omnimapper)
omnimapper_prefer_fast_blas(omnimapper)
install(TARGETS omnimapper EXPORT omnimapperTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_link_libraries(omnimapper PRIVATE omnimapper::eval)
target_sources(omnimapper PRIVATE run_command.cpp compare_command.cpp plugins_command.cpp)
target_link_libraries(omnimapper PRIVATE omnimapper::runner omnimapper::plugins)
target_sources(omnimapper PRIVATE perturb_odometry_command.cpp)
target_sources(omnimapper PRIVATE simulate_command.cpp)
target_link_libraries(omnimapper PRIVATE omnimapper::sim)
target_sources(omnimapper PRIVATE register_command.cpp)
target_link_libraries(omnimapper PRIVATE omnimapper::registration nlohmann_json::nlohmann_json)
target_sources(omnimapper PRIVATE report_command.cpp)
target_link_libraries(omnimapper PRIVATE omnimapper::report)
