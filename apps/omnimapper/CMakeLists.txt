# The command-line program is pieces loaded on demand (launcher.cpp and
# docs/architecture.md say why): the `omnimapper` launcher (libc only), which
# answers --version and loads the command module libomnimapper_cli.so (core,
# backend, io, eval, runner and the plugins without heavy dependencies); that
# module loads the tools module libomnimapper_cli_tools.so for the commands
# that need the simulator or the 3D registration library, and the stock
# plugin modules (PCL, OpenCV, Open3D) when a config names one of their types.
# Every module is written to this folder of the build tree and installed in
# lib/omnimapper/, beside the manifest that maps plugin types to modules.
set(OMNIMAPPER_MODULE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
set(OMNIMAPPER_MODULE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/omnimapper")

# omnimapper_module_link_options(target): a module exports only what its
# sources mark default-visible; the static OmniMapper libraries inside it stay
# local (--exclude-libs), so two modules never see each other's copies; an
# unresolved symbol is a link error, not a run-time one; only libraries the
# module really calls become its dependencies (--as-needed).
function(omnimapper_module_link_options target)
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY "${OMNIMAPPER_MODULE_DIR}")
  target_link_options(${target} PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--as-needed")
  # Under clang's sanitizers the runtime is linked into the executable only
  # (the launcher, a test), so a module's calls into it are undefined until
  # it is loaded there: --no-undefined would reject every sanitized module.
  if(NOT (CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND
          (OMNIMAPPER_ASAN OR OMNIMAPPER_TSAN OR OMNIMAPPER_FUZZ)))
    target_link_options(${target} PRIVATE "LINKER:--no-undefined")
  endif()
  omnimapper_set_warnings(${target})
endfunction()

set(omnimapper_cli_common_sources cli_app.cpp cli_common.cpp module_paths.cpp tool_commands.cpp)

add_library(omnimapper_cli MODULE
  cli_main.cpp
  ${omnimapper_cli_common_sources}
  optimize_command.cpp
  eval_command.cpp
  run_command.cpp
  compare_command.cpp
  plugins_command.cpp
  report_command.cpp)
# report is the runner's (the report a run writes at its end).
target_link_libraries(omnimapper_cli PRIVATE
  omnimapper::core omnimapper::backend omnimapper::io omnimapper::eval omnimapper::runner
  omnimapper::report omnimapper::plugins_linked nlohmann_json::nlohmann_json CLI11::CLI11
  ${CMAKE_DL_LIBS})
target_compile_definitions(omnimapper_cli PRIVATE OMNIMAPPER_VERSION="${PROJECT_VERSION}")
omnimapper_module_link_options(omnimapper_cli)
omnimapper_prefer_fast_blas(omnimapper_cli)

add_library(omnimapper_cli_tools MODULE
  tools_main.cpp
  ${omnimapper_cli_common_sources}
  generate_graph_command.cpp
  perturb_odometry_command.cpp
  simulate_command.cpp
  register_command.cpp)
target_link_libraries(omnimapper_cli_tools PRIVATE
  omnimapper::core omnimapper::io omnimapper::eval omnimapper::sim omnimapper::registration
  nlohmann_json::nlohmann_json CLI11::CLI11 ${CMAKE_DL_LIBS})
target_compile_definitions(omnimapper_cli_tools PRIVATE OMNIMAPPER_VERSION="${PROJECT_VERSION}")
omnimapper_module_link_options(omnimapper_cli_tools)

# The stock plugin modules: one per heavy group of plugins/plugin_groups.h,
# each the group's static library behind the two entry points of
# core/plugin/plugin_module.h.
set(omnimapper_plugin_modules "")
foreach(group IN ITEMS pcl opencv open3d)
  if(group STREQUAL "pcl")
    set(register registerPclPlugins)
  elseif(group STREQUAL "opencv")
    set(register registerOpenCvPlugins)
  else()
    set(register registerOpen3dPlugins)
  endif()
  add_library(omnimapper_module_${group} MODULE ${PROJECT_SOURCE_DIR}/plugins/groups/module_entry.cpp)
  target_link_libraries(omnimapper_module_${group} PRIVATE omnimapper::plugins_${group})
  target_compile_definitions(omnimapper_module_${group} PRIVATE
    OMNIMAPPER_MODULE_REGISTER=${register})
  omnimapper_module_link_options(omnimapper_module_${group})
  list(APPEND omnimapper_plugin_modules omnimapper_module_${group})
endforeach()

# The manifest, written by loading every stock module once (so it lists what
# the modules really register), beside the modules.
add_executable(omnimapper_plugin_manifest plugin_manifest_tool.cpp)
target_link_libraries(omnimapper_plugin_manifest PRIVATE omnimapper::core)
omnimapper_set_warnings(omnimapper_plugin_manifest)
set(omnimapper_module_files "")
foreach(m IN LISTS omnimapper_plugin_modules)
  list(APPEND omnimapper_module_files "$<TARGET_FILE:${m}>")
endforeach()
set(OMNIMAPPER_PLUGIN_MANIFEST "${OMNIMAPPER_MODULE_DIR}/plugin_modules.manifest")
add_custom_command(OUTPUT "${OMNIMAPPER_PLUGIN_MANIFEST}"
  COMMAND omnimapper_plugin_manifest "${OMNIMAPPER_PLUGIN_MANIFEST}" ${omnimapper_module_files}
  DEPENDS omnimapper_plugin_manifest ${omnimapper_plugin_modules}
  COMMENT "Writing plugin_modules.manifest (the types of the stock plugin modules)"
  VERBATIM)
add_custom_target(omnimapper_plugin_modules ALL DEPENDS "${OMNIMAPPER_PLUGIN_MANIFEST}")

file(RELATIVE_PATH omnimapper_cli_module_relative "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_LIBDIR}/omnimapper")
add_executable(omnimapper launcher.cpp)
target_link_libraries(omnimapper PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(omnimapper PRIVATE
  OMNIMAPPER_VERSION="${PROJECT_VERSION}"
  OMNIMAPPER_CLI_MODULE_RELATIVE="${omnimapper_cli_module_relative}")
omnimapper_set_warnings(omnimapper)
# Building (or depending on) the program builds every module and the manifest.
add_dependencies(omnimapper omnimapper_cli omnimapper_cli_tools omnimapper_plugin_modules)

install(TARGETS omnimapper EXPORT omnimapperTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS omnimapper_cli omnimapper_cli_tools ${omnimapper_plugin_modules}
        LIBRARY DESTINATION ${OMNIMAPPER_MODULE_INSTALL_DIR})
install(FILES "${OMNIMAPPER_PLUGIN_MANIFEST}" DESTINATION ${OMNIMAPPER_MODULE_INSTALL_DIR})
