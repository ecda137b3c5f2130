# The omnimapper Python package (docs/python.md): the pybind11 module
# omnimapper._core plus the pure-Python files of python/omnimapper/, laid out
# in ${PROJECT_BINARY_DIR}/python/omnimapper so that PYTHONPATH=build/python
# imports the build tree, and installed by `cmake --install` (component
# "python") into ${OMNIMAPPER_PYTHON_INSTALL_DIR}/omnimapper.
#
# The interpreter is the one the top-level CMakeLists found (Python3_EXECUTABLE,
# Debian's /usr/bin/python3 by default); the module's ABI tag is its.

set(OMNIMAPPER_PYTHON_PACKAGE_DIR "${PROJECT_BINARY_DIR}/python/omnimapper")
set(OMNIMAPPER_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the omnimapper package, relative to the prefix (Debian's layout)")

# NO_EXTRAS: no LTO (the static OmniMapper libraries are not built with it)
# and no strip; the visibility of the module's own symbols is still hidden.
pybind11_add_module(omnimapper_python MODULE NO_EXTRAS
  src/module.cpp
  src/core_bindings.cpp
  src/read_bindings.cpp
  src/optimize_bindings.cpp
  src/eval_bindings.cpp
  src/run_bindings.cpp)
set_target_properties(omnimapper_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY "${OMNIMAPPER_PYTHON_PACKAGE_DIR}")
target_link_libraries(omnimapper_python PRIVATE
  omnimapper::runner omnimapper::plugins omnimapper::io omnimapper::eval omnimapper::core)
omnimapper_set_warnings(omnimapper_python)
omnimapper_prefer_fast_blas(omnimapper_python)

# The pure-Python files, copied at configure time (CMake re-configures when
# one changes).
set(_omnimapper_python_files __init__.py eval.py)
foreach(f IN LISTS _omnimapper_python_files)
  configure_file(omnimapper/${f} "${OMNIMAPPER_PYTHON_PACKAGE_DIR}/${f}" COPYONLY)
endforeach()

install(TARGETS omnimapper_python
        LIBRARY DESTINATION "${OMNIMAPPER_PYTHON_INSTALL_DIR}/omnimapper" COMPONENT python)
list(TRANSFORM _omnimapper_python_files PREPEND "${OMNIMAPPER_PYTHON_PACKAGE_DIR}/")
install(FILES ${_omnimapper_python_files}
        DESTINATION "${OMNIMAPPER_PYTHON_INSTALL_DIR}/omnimapper" COMPONENT python)
