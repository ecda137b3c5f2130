#include "omnimapper/core/graph/backend.h"

#include <spdlog/fmt/fmt.h>

#include <cmath>

namespace omnimapper::core {

std::string toString(BackendMode mode) {
  switch (mode) {
    case BackendMode::kBatch: return "batch";
    case BackendMode::kSliding: return "sliding";
    case BackendMode::kFixedLag: return "fixed_lag";
  }
  return "batch";
}

Result<BackendMode> parseBackendMode(const std::string& text) {
  if (text == "batch") return BackendMode::kBatch;
  if (text == "sliding" || text == "incremental") return BackendMode::kSliding;
  if (text == "fixed_lag") return BackendMode::kFixedLag;
  return Status::Error("unknown backend mode '" + text + "'; expected batch, sliding or fixed_lag");
}

std::string toString(SolverType solver) {
  return solver == SolverType::kDogleg ? "dogleg" : "levenberg_marquardt";
}

Result<SolverType> parseSolverType(const std::string& text) {
  if (text == "lm" || text == "levenberg_marquardt") return SolverType::kLevenbergMarquardt;
  if (text == "dogleg") return SolverType::kDogleg;
  return Status::Error("unknown solver '" + text + "'; expected levenberg_marquardt (lm) or dogleg");
}

namespace {

Status checkRange(const char* name, double value, double lo, double hi, bool lo_open = false) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return Status::Ok();
  return Status::Error(std::string("backend.") + name + " = " + fmt::format("{}", value) +
                       " is out of range " + (lo_open ? "(" : "[") + fmt::format("{}", lo) + ", " +
                       fmt::format("{}", hi) + "]");
}

}  // namespace

Status BackendOptions::validate() const {
  const Status checks[] = {
      checkRange("max_iterations", max_iterations, 1, 10000),
      checkRange("max_iterations_per_update", max_iterations_per_update, 1, 1000),
      checkRange("initial_trust_region_radius", initial_trust_region_radius, 0, 1e16, true),
      checkRange("function_tolerance", function_tolerance, 0, 1, true),
      checkRange("parameter_tolerance", parameter_tolerance, 0, 1, true),
      checkRange("gradient_tolerance", gradient_tolerance, 0, 1, true),
      checkRange("num_threads", num_threads, 1, 64),
      checkRange("window_size", window_size, 1, 1e6),
      checkRange("relinearize_threshold", relinearize_threshold, 0, 1e300, true),
      checkRange("batch_every", batch_every, 0, 1e9),
      checkRange("loop_span_chi2_per_dim", loop_span_chi2_per_dim, 0, 1e300),
      checkRange("auto_batch_tolerance", auto_batch_tolerance, 0, 1e300),
      checkRange("lag", lag, 2, 1e7),
  };
  for (const Status& s : checks)
    if (!s.ok()) return s;
  return Status::Ok();
}

}  // namespace omnimapper::core
