# omnimapper::runner: the offline run loop behind `omnimapper run`
# (runMapping), shared by the CLI and by programs with their own plugins,
# runCompare behind `omnimapper compare` (hence eval), optimizeGraph behind
# `omnimapper optimize` and evaluateFiles behind `omnimapper eval`.
# (Its one helper thread needs no Threads::Threads on glibc >= 2.34.)
omnimapper_add_library(runner
  SOURCES
    run_setup.cpp
    run_mapping.cpp
    run_summary.cpp
    run_record.cpp
    compare.cpp
    run_overrides.cpp
    config_plugins.cpp
    optimize_graph.cpp
    evaluate_files.cpp
    loop_closure_report.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io omnimapper::eval
  PRIVATE_DEPS omnimapper::backend omnimapper::report)
