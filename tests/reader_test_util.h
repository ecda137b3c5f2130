// Helpers for dataset-reader tests.
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include "omnimapper/core/data/dataset_reader.h"

namespace omnimapper::testing {

/// Every element next() yields, failing the test on a read error.
inline std::vector<core::Element> drain(core::DatasetReader& r) {
  std::vector<core::Element> out;
  while (true) {
    auto e = r.next();
    EXPECT_TRUE(e.ok()) << e.error();
    if (!e.ok() || !e->has_value()) break;
    out.push_back(**e);
  }
  return out;
}

}  // namespace omnimapper::testing
