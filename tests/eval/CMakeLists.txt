# Tests of omnimapper::eval and of the trajectory type and files it evaluates
# (core::Trajectory, io::readTrajectory / writers).
foreach(name
    trajectory_test
    trajectory_file_test
    statistics_test
    association_test
    alignment_test
    ape_test
    rpe_test
    kitti_drift_test
    relation_error_test
    svg_plot_test
    evaluation_test
    json_report_test)
  omnimapper_add_test(${name} SOURCES ${name}.cpp
                      LIBS omnimapper::eval omnimapper::io LABELS unit)
endforeach()

# Dataset tests on ../shared/data: evo's reference results and the real trajectory files.
foreach(name
    evo_reference_test
    trajectory_dataset_test)
  omnimapper_add_test(${name} SOURCES ${name}.cpp
                      LIBS omnimapper::eval omnimapper::io LABELS dataset)
endforeach()
