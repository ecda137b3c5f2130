# The command-line program is two pieces (launcher.cpp says why): the module
# libomnimapper_cli.so with every command, and the `omnimapper` launcher,
# which links nothing heavy, answers --version and loads the module.
add_library(omnimapper_cli MODULE
  cli_main.cpp
  cli_common.cpp
  optimize_command.cpp
  eval_command.cpp
  generate_graph_command.cpp
  run_command.cpp
  compare_command.cpp
  plugins_command.cpp
  perturb_odometry_command.cpp
  simulate_command.cpp
  register_command.cpp
  report_command.cpp)
target_link_libraries(omnimapper_cli PRIVATE
  omnimapper::core omnimapper::backend omnimapper::io omnimapper::eval omnimapper::runner
  omnimapper::plugins omnimapper::sim omnimapper::registration omnimapper::report
  nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(omnimapper_cli PRIVATE OMNIMAPPER_VERSION="${PROJECT_VERSION}")
# Only the entry point is exported (cli_main.cpp marks it default).
set_target_properties(omnimapper_cli PROPERTIES
  PREFIX "lib"
  CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
omnimapper_set_warnings(omnimapper_cli)
omnimapper_prefer_fast_blas(omnimapper_cli)

file(RELATIVE_PATH omnimapper_cli_module_relative "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_LIBDIR}/omnimapper")
add_executable(omnimapper launcher.cpp)
target_link_libraries(omnimapper PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(omnimapper PRIVATE
  OMNIMAPPER_VERSION="${PROJECT_VERSION}"
  OMNIMAPPER_CLI_MODULE_RELATIVE="${omnimapper_cli_module_relative}")
omnimapper_set_warnings(omnimapper)
# Building (or depending on) the program builds the module.
add_dependencies(omnimapper omnimapper_cli)

install(TARGETS omnimapper EXPORT omnimapperTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS omnimapper_cli LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/omnimapper)
