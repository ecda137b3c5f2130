add_executable(omnimapper
  main.cpp
  optimize_command.cpp)
target_link_libraries(omnimapper PRIVATE omnimapper::core omnimapper::backend omnimapper::io CLI11::CLI11)
omnimapper_set_warnings(omnimapper)
install(TARGETS omnimapper EXPORT omnimapperTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
