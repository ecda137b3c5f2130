// The core vocabulary types every stock plugin uses, made available in the
// omnimapper::plugins namespace once instead of per file: a plugin .cpp says
// Result<T>, Status and Timestamp as the core headers do. Only these three,
// the types every reader and plugin signature carries; anything else is
// spelled with its namespace or aliased locally.
#pragma once

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::plugins {

using core::Result;
using core::Status;
using core::Timestamp;

}  // namespace omnimapper::plugins
