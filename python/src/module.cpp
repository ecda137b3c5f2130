// The compiled part of the omnimapper Python package (omnimapper._core); the
// package's __init__.py and eval.py (python/omnimapper/) re-export it with
// the Python-side conveniences. See docs/python.md.
#include "bindings.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "OmniMapper's C++ library: runs, pose-graph optimisation, evaluation, readers";
  omnimapper::python::bindCore(m);
  omnimapper::python::bindRead(m);
  omnimapper::python::bindOptimize(m);
  omnimapper::python::bindEval(m);
  omnimapper::python::bindRun(m);
}
