omnimapper_add_library(backend
  SOURCES
    ceres_backend.cpp
    ceres_adapters.cpp
    sparse_lm.cpp
    marginalization.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS Ceres::ceres)

