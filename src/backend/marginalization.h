// Private: marginalisation of variables out of a factor graph into one
// linearised Gaussian prior on their Markov blanket (fixed-lag smoothing).
#pragma once

#include <functional>
#include <memory>
#include <set>
#include <vector>

#include "omnimapper/core/graph/linearized_factor.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::backend::internal {

/// Linearises `factors` at the values given by `lookup`, eliminates the keys in
/// `marginalize` and returns the prior on the remaining keys of those factors
/// (nullptr when none remain). `lookup` returns the current variable of a key.
core::Result<std::shared_ptr<core::LinearizedFactor>> marginalizeOut(
    const std::vector<const core::Factor*>& factors, const std::set<core::Key>& marginalize,
    const std::function<const core::Variable&(core::Key)>& lookup);

}  // namespace omnimapper::backend::internal
