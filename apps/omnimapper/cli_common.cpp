#include "cli_common.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

namespace omnimapper::apps {

void orThrow(const core::Status& s) {
  if (!s.ok()) throw std::runtime_error(s.message());
}

void setGuardedCallback(CLI::App* cmd, int* exit_code, std::function<int()> body) {
  const std::string name = cmd->get_name();
  cmd->callback([name, exit_code, body = std::move(body)]() {
    try {
      *exit_code = body();
    } catch (const std::exception& e) {
      std::cerr << "omnimapper " << name << ": error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

CLI::Validator finiteIn(double lo, double hi) {
  char range[96];
  std::snprintf(range, sizeof(range), "a finite number in [%g, %g]", lo, hi);
  const std::string expected = range;
  return CLI::Validator(
      [lo, hi, expected](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size()) {
          return "'" + text + "' is not a number; expected " + expected;
        }
        if (!std::isfinite(v) || v < lo || v > hi) return "'" + text + "': expected " + expected;
        return std::string();
      },
      expected);
}

void addEvaluationArgs(CLI::App* cmd, EvaluationArgs* args, const EvaluationArgsHelp& help) {
  cmd->add_option("--align", args->align, help.align)
      ->check(CLI::IsMember(help.align_modes))
      ->capture_default_str();
  cmd->add_option("--delta", args->delta, "RPE delta")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--delta-unit", args->delta_unit, "RPE delta unit: m, s or frames")
      ->check(CLI::IsMember({"m", "s", "frames"}))
      ->capture_default_str();
  cmd->add_option("--order", args->order, help.order)
      ->check(CLI::IsMember({"fail", "skip", "reorder"}))
      ->capture_default_str();
  cmd->add_option("--max-diff", args->max_diff,
                  "largest time difference of associated poses, seconds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

eval::EvaluationOptions toEvaluationOptions(const EvaluationArgs& args,
                                            eval::EvaluationOptions options) {
  options.alignment = orThrow(eval::parseAlignmentMode(args.align));
  options.rpe.delta = args.delta;
  options.rpe.unit = orThrow(eval::parseDeltaUnit(args.delta_unit));
  options.association.max_diff_s = args.max_diff;
  return options;
}

io::OrderPolicy orderPolicyOf(const EvaluationArgs& args) {
  return orThrow(io::parseOrderPolicy(args.order));
}

}  // namespace omnimapper::apps
