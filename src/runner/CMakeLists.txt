# omnimapper::runner: the offline run loop behind `omnimapper run`
# (runMapping), shared by the CLI and by programs with their own plugins.
# (Its one helper thread needs no Threads::Threads on glibc >= 2.34.)
omnimapper_add_library(runner
  SOURCES
    run_setup.cpp
    run_mapping.cpp
    run_summary.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io
  PRIVATE_DEPS omnimapper::backend)
