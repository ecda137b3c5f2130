// ErrorStats: the summary statistics of a list of errors, defined as evo
// (github.com/MichaelGrupp/evo, evo/core/metrics.py) defines them so that the
// numbers are comparable: std is the population standard deviation (divides by
// n), median averages the two middle values of an even count, rmse is
// sqrt(sse / n). All statistics are 0 for an empty list (count == 0).
#pragma once

#include <cstddef>
#include <vector>

namespace omnimapper::eval {

struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;  ///< sum of squared errors
};

ErrorStats computeStats(const std::vector<double>& errors);

/// The p-quantile of `values` (p in [0, 1]), interpolating linearly between
/// the order statistics at p (n - 1) (numpy's default); 0 for an empty list.
double percentile(std::vector<double> values, double p);

}  // namespace omnimapper::eval
