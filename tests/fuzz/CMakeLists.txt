# Fuzz targets (issue 14): one entry function per input format
# (fuzz_targets.h) in omnimapper_fuzz_targets, used by
#   * the libFuzzer programs fuzz_<target> (OMNIMAPPER_FUZZ=ON, clang; run
#     them with scripts/fuzz.sh), and
#   * fuzz_regression_test (label unit, every build with tests): replays the
#     committed seeds/ and regressions/ inputs.
add_library(omnimapper_fuzz_targets STATIC fuzz_folder.cpp reader_targets.cpp text_targets.cpp)
target_link_libraries(omnimapper_fuzz_targets PUBLIC
  omnimapper::io omnimapper::plugin_carmen omnimapper::plugin_tum_rgbd
  omnimapper::plugin_pcd_sequence omnimapper::plugin_kaist omnimapper::plugin_csv_log
  omnimapper::plugin_kitti_velodyne omnimapper::plugin_seven_scenes omnimapper::plugin_redwood
  omnimapper::plugin_euroc omnimapper::plugin_g2o_graph spdlog::spdlog)
omnimapper_set_warnings(omnimapper_fuzz_targets)

# Target folder name -> entry function.
set(_omnimapper_fuzz_entries
  carmen=fuzzCarmen tum_rgbd=fuzzTumRgbd pcd_sequence=fuzzPcdSequence kaist=fuzzKaist
  csv_log=fuzzCsvLog kitti_velodyne=fuzzKittiVelodyne seven_scenes=fuzzSevenScenes
  redwood=fuzzRedwood euroc=fuzzEuroc g2o_reader=fuzzG2oReader graph_file=fuzzGraphFile
  trajectory_file=fuzzTrajectoryFile config=fuzzConfig)

if(OMNIMAPPER_FUZZ)
  set(_omnimapper_fuzz_programs)
  foreach(entry IN LISTS _omnimapper_fuzz_entries)
    string(REPLACE "=" ";" pair "${entry}")
    list(GET pair 0 name)
    list(GET pair 1 function)
    add_executable(fuzz_${name} libfuzzer_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE OMNIMAPPER_FUZZ_TARGET=${function})
    target_link_libraries(fuzz_${name} PRIVATE omnimapper_fuzz_targets)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    omnimapper_set_warnings(fuzz_${name})
    list(APPEND _omnimapper_fuzz_programs fuzz_${name})
  endforeach()
  # `cmake --build build-fuzz --target fuzz_all` builds the programs and only their libraries.
  add_custom_target(fuzz_all DEPENDS ${_omnimapper_fuzz_programs})
endif()

if(OMNIMAPPER_BUILD_TESTS)
  omnimapper_add_test(fuzz_regression_test SOURCES fuzz_regression_test.cpp
                      LIBS omnimapper_fuzz_targets LABELS unit)
  target_compile_definitions(fuzz_regression_test PRIVATE
                             OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
