// The Ceres backend for the backend tests: createCeresBackend, failing the
// test (and returning null) when the options are refused.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "omnimapper/backend/ceres_backend.h"

namespace omnimapper::testing {

inline std::unique_ptr<core::Backend> makeBackend(const core::BackendOptions& options) {
  auto backend = backend::createCeresBackend(options);
  EXPECT_TRUE(backend.ok()) << backend.error();
  return backend.ok() ? std::move(*backend) : nullptr;
}

}  // namespace omnimapper::testing
