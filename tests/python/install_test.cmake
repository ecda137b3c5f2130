# python_install_test: installs the "python" component of BUILD_DIR into
# PREFIX and imports omnimapper from PREFIX/INSTALL_SUBDIR with a clean
# environment (no build tree on PYTHONPATH); fails unless the module found is
# the installed one and it works.
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --component python
                        --prefix "${PREFIX}"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install --component python failed (${rc})")
endif()
set(site "${PREFIX}/${INSTALL_SUBDIR}")
foreach(f omnimapper/__init__.py omnimapper/eval.py)
  if(NOT EXISTS "${site}/${f}")
    message(FATAL_ERROR "not installed: ${site}/${f}")
  endif()
endforeach()
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH "PYTHONPATH=${site}" PYTHONDONTWRITEBYTECODE=1
          ${PYTHON} -c
          "import omnimapper, os; print(os.path.dirname(omnimapper._core.__file__)); print(omnimapper.Timestamp.from_seconds(1.5).ns)"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import from the installed package failed:\n${err}")
endif()
string(REPLACE "\n" ";" lines "${out}")
list(GET lines 0 where)
list(GET lines 1 ns)
file(REAL_PATH "${site}/omnimapper" expected)
file(REAL_PATH "${where}" got)
if(NOT got STREQUAL expected)
  message(FATAL_ERROR "imported ${got}, expected the installed ${expected}")
endif()
if(NOT ns STREQUAL "1500000000")
  message(FATAL_ERROR "Timestamp.from_seconds(1.5).ns = ${ns}, expected 1500000000")
endif()
message(STATUS "installed package imported from ${got}")
