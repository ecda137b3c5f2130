// CeresBackend: the Backend implemented on Ceres Solver.
//
// Variables live in stable per-key parameter arrays; each core Factor is
// adapted once into a ceres::CostFunction that stays alive across updates.
// Poses use OmniMapper's own manifolds (SE(2): angle; SE(3): unit quaternion
// plus translation) whose Plus is core::retract, so the factors' analytic
// tangent Jacobians are used unchanged. Sparse Cholesky runs through
// SuiteSparse/CHOLMOD.
//
// Each update() builds a ceres::Problem holding only the active variables,
// the factors touching them and the boundary variables as constants, so its
// cost scales with the active set, not the graph (see docs/backend.md).
//
// Thread-safety: not thread-safe (see core::Backend).
#pragma once

#include <memory>

#include "omnimapper/core/graph/backend.h"

namespace omnimapper::backend {

/// Fails when options.validate() fails.
core::Result<std::unique_ptr<core::Backend>> createCeresBackend(const core::BackendOptions& options);

}  // namespace omnimapper::backend
