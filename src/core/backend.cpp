#include "omnimapper/core/graph/backend.h"

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/core/base/param_range.h"

namespace omnimapper::core {

namespace {
constexpr EnumName<BackendMode> kBackendModeNames[] = {{BackendMode::kBatch, "batch"},
                                                       {BackendMode::kSliding, "sliding"},
                                                       {BackendMode::kFixedLag, "fixed_lag"},
                                                       {BackendMode::kSliding, "incremental"}};
constexpr EnumName<SolverType> kSolverNames[] = {
    {SolverType::kLevenbergMarquardt, "levenberg_marquardt"},
    {SolverType::kDogleg, "dogleg"},
    {SolverType::kLevenbergMarquardt, "lm"}};
}  // namespace

std::string toString(BackendMode mode) { return enumName(kBackendModeNames, mode); }

Result<BackendMode> parseBackendMode(const std::string& text) {
  return parseEnum(kBackendModeNames, text, "backend mode");
}

std::string toString(SolverType solver) { return enumName(kSolverNames, solver); }

Result<SolverType> parseSolverType(const std::string& text) {
  return parseEnum(kSolverNames, text, "solver");
}

Status BackendOptions::validate() const {
  return firstError({
      checkRange("backend.max_iterations", max_iterations, ParamRange::closed(1, 10000)),
      checkRange("backend.max_iterations_per_update", max_iterations_per_update,
                 ParamRange::closed(1, 1000)),
      checkRange("backend.initial_trust_region_radius", initial_trust_region_radius,
                 ParamRange::openLow(0, 1e16)),
      checkRange("backend.function_tolerance", function_tolerance, ParamRange::openLow(0, 1)),
      checkRange("backend.parameter_tolerance", parameter_tolerance, ParamRange::openLow(0, 1)),
      checkRange("backend.gradient_tolerance", gradient_tolerance, ParamRange::openLow(0, 1)),
      checkRange("backend.num_threads", num_threads, ParamRange::closed(1, 64)),
      checkRange("backend.window_size", window_size, ParamRange::closed(1, 1e6)),
      checkRange("backend.relinearize_threshold", relinearize_threshold,
                 ParamRange::openLow(0, 1e300)),
      checkRange("backend.batch_every", batch_every, ParamRange::closed(0, 1e9)),
      checkRange("backend.loop_span_chi2_per_dim", loop_span_chi2_per_dim,
                 ParamRange::closed(0, 1e300)),
      checkRange("backend.auto_batch_tolerance", auto_batch_tolerance,
                 ParamRange::closed(0, 1e300)),
      checkRange("backend.lag", lag, ParamRange::closed(2, 1e7)),
  });
}

}  // namespace omnimapper::core
