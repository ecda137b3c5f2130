// What the subcommands share: turning library errors into the exception the
// callback guard prints, the guard itself, and the evaluation options that
// `eval` and `compare` both offer.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::apps {

/// The value of `r`, or a std::runtime_error with its message.
template <typename T>
T orThrow(core::Result<T> r) {
  if (!r.ok()) throw std::runtime_error(r.error());
  return std::move(r).value();
}
/// Throws a std::runtime_error with the message of a failed `s`.
void orThrow(const core::Status& s);

/// Makes `body` the callback of `cmd`: its return value is the exit code; an
/// exception prints "omnimapper <name>: error: <what>" to stderr and exits 1.
void setGuardedCallback(CLI::App* cmd, int* exit_code, std::function<int()> body);

/// A CLI11 check: a finite number in [lo, hi]. CLI::Range lets NaN through
/// (every comparison with NaN is false), this one names it.
CLI::Validator finiteIn(double lo, double hi);

/// A required positional (or option) naming a file that must exist.
template <typename T>
CLI::Option* addRequiredFile(CLI::App* cmd, const std::string& name, T& target,
                             const std::string& help) {
  return cmd->add_option(name, target, help)->required()->check(CLI::ExistingFile);
}

/// The association, alignment and RPE options of `eval` and `compare`.
struct EvaluationArgs {
  std::string align = "se3";
  double delta = 1.0;
  std::string delta_unit = "frames";
  std::string order = "fail";
  double max_diff = 0.01;
};

/// The parts of the option help that differ between the commands.
struct EvaluationArgsHelp {
  std::string align;                     ///< --align
  std::vector<std::string> align_modes;  ///< what --align accepts
  std::string order;                     ///< --order
};

/// Adds --align, --delta, --delta-unit, --order and --max-diff to `cmd`.
void addEvaluationArgs(CLI::App* cmd, EvaluationArgs* args, const EvaluationArgsHelp& help);

/// `options` with the alignment, RPE delta and association of `args` set.
eval::EvaluationOptions toEvaluationOptions(const EvaluationArgs& args,
                                            eval::EvaluationOptions options = {});
/// The --order policy.
io::OrderPolicy orderPolicyOf(const EvaluationArgs& args);

}  // namespace omnimapper::apps
