// A core::Mapper on the real (Ceres) backend with default backend options,
// for the tests that drive plugins against a Mapper by hand. Tests including
// this link omnimapper::backend.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/mapper/mapper.h"

namespace omnimapper::testing {

/// The Mapper of `options`, or null (and a test failure, with the error) when
/// the options are refused.
inline std::unique_ptr<core::Mapper> makeCeresMapper(const core::MapperOptions& options) {
  auto backend = backend::createCeresBackend(core::BackendOptions());
  EXPECT_TRUE(backend.ok()) << backend.error();
  if (!backend.ok()) return nullptr;
  auto mapper = core::Mapper::create(options, std::move(backend).value());
  EXPECT_TRUE(mapper.ok()) << mapper.error();
  return mapper.ok() ? std::move(mapper).value() : nullptr;
}

/// The default Mapper of `dimension` (2 or 3).
inline std::unique_ptr<core::Mapper> makeCeresMapper(int dimension) {
  core::MapperOptions options;
  options.dimension = dimension;
  return makeCeresMapper(options);
}

}  // namespace omnimapper::testing
