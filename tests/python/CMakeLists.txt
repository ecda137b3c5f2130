# pytest tests of the Python bindings (docs/python.md), run by ctest with the
# interpreter the module was built for. Label unit: only the committed
# fixtures under configs/data; label dataset: ../shared/data (OMNIMAPPER_DATA).
# The tests compare with the CLI, so they need the omnimapper program.
if(NOT TARGET omnimapper)
  message(STATUS "Python tests skipped: they compare with the CLI (OMNIMAPPER_BUILD_APPS is OFF)")
  return()
endif()

# PYTHONDONTWRITEBYTECODE: no __pycache__ in the source tree.
set(_omnimapper_pytest_env
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "OMNIMAPPER_CLI=$<TARGET_FILE:omnimapper>"
  "OMNIMAPPER_DATA_DEFAULT=${OMNIMAPPER_DATA}")

function(omnimapper_add_pytest name file label)
  add_test(NAME ${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(${name} PROPERTIES LABELS ${label}
                       ENVIRONMENT "${_omnimapper_pytest_env}")
endfunction()

omnimapper_add_pytest(python_optimize_test test_optimize.py unit)
omnimapper_add_pytest(python_eval_test test_eval.py unit)
omnimapper_add_pytest(python_run_test test_run.py unit)
omnimapper_add_pytest(python_plugin_test test_plugin.py unit)
omnimapper_add_pytest(python_read_test test_read.py unit)
omnimapper_add_pytest(python_dataset_test test_dataset.py dataset)

# `cmake --install` of the python component into a scratch prefix, then an
# import from there (not from the build tree).
add_test(NAME python_install_test
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_prefix
                 -DINSTALL_SUBDIR=${OMNIMAPPER_PYTHON_INSTALL_DIR}
                 -DPYTHON=${Python3_EXECUTABLE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(python_install_test PROPERTIES LABELS unit)
