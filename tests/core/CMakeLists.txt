# Unit tests of omnimapper::core: one file per public header, plus the
# Jacobian check of every factor against numeric differentiation.
foreach(name
    key_test
    timestamp_test
    so3_test
    pose2_test
    pose3_test
    variable_test
    values_test
    noise_model_test
    robust_kernel_test
    factor_jacobian_test
    geodetic_test
    plane_factors_test)
  omnimapper_add_test(${name} SOURCES ${name}.cpp LIBS omnimapper::core LABELS unit)
endforeach()
# IMU preintegration and factors (issue 12).
omnimapper_add_test(imu_preintegration_test SOURCES imu_preintegration_test.cpp
                    LIBS omnimapper::core LABELS unit)
omnimapper_add_test(imu_factor_test SOURCES imu_factor_test.cpp LIBS omnimapper::core LABELS unit)
