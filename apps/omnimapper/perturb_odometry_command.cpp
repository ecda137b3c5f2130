// `omnimapper perturb-odometry LOG -o OUT --seed S`: rewrites a CARMEN log so
// that its odometry drifts like a real wheel odometry, while the scans stay
// as they are (sim::perturbCarmenLog; the drift model is documented in
// omnimapper/sim/odometry_drift.h). The original log stays the reference
// (`omnimapper eval LOG est.tum`).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "tool_commands.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/text_file.h"
#include "omnimapper/sim/odometry_drift.h"

namespace omnimapper::apps {

namespace {

struct PerturbArgs {
  std::string input;
  std::string output;
  unsigned long long seed = 1;
  sim::OdometryDriftOptions drift;
};

int fail(const std::string& message) {
  std::cerr << "omnimapper perturb-odometry: " << message << "\n";
  return 1;
}

int runPerturb(const PerturbArgs& a) {
  auto text = io::readWholeFile(a.input);
  if (!text.ok()) return fail(text.error());
  sim::OdometryDriftOptions drift = a.drift;
  drift.seed = a.seed;
  const std::string name = std::filesystem::path(a.input).filename().string();
  auto log = sim::perturbCarmenLog(*text, name, drift);
  if (!log.ok()) return fail(log.error());
  if (log->lasers == 0) return fail(a.input + ": no FLASER, RLASER or ROBOTLASER1 line to perturb");
  if (core::Status s = io::writeFileAtomic(a.output, log->text); !s) return fail(s.message());
  std::cout << "wrote " << a.output << ": " << log->lasers << " laser messages over " << log->path_m
            << " m with perturbed odometry (" << log->replaced_odom
            << " original ODOM lines replaced); final pose off by "
            << log->end_error.translation().norm() << " m, "
            << std::abs(log->end_error.theta()) / (M_PI / 180.0) << " deg\n";
  return 0;
}

}  // namespace

void registerPerturbOdometryCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PerturbArgs>();
  sim::OdometryDriftOptions& d = args->drift;
  CLI::App* cmd =
      app.add_subcommand("perturb-odometry", toolCommandDescription("perturb-odometry"));
  addRequiredFile(cmd, "log", args->input, "CARMEN log (.log/.clf, plain or gzip)");
  cmd->add_option("-o,--output", args->output, "output log (plain text)")->required();
  cmd->add_option("--seed", args->seed, "random seed")->capture_default_str();
  // The bounds are sim::OdometryDriftOptions::validate()'s, checked here
  // already so the message names the flag.
  using L = sim::OdometryDriftOptions::Limits;
  cmd->add_option("--scale-error", d.scale_error, "translation scale error (fraction)")
      ->check(finiteIn(-L::kMaxScaleError, L::kMaxScaleError))
      ->capture_default_str();
  cmd->add_option("--rotation-scale-error", d.rotation_scale_error,
                  "rotation scale error (fraction)")
      ->check(finiteIn(-L::kMaxScaleError, L::kMaxScaleError))
      ->capture_default_str();
  cmd->add_option("--heading-drift", d.heading_drift_deg_per_m,
                  "heading drift, degrees per metre travelled")
      ->check(finiteIn(-L::kMaxHeadingDriftDegPerM, L::kMaxHeadingDriftDegPerM))
      ->capture_default_str();
  cmd->add_option("--sigma-translation", d.sigma_translation,
                  "translation white noise, m per sqrt(m)")
      ->check(finiteIn(0.0, L::kMaxSigmaTranslation))
      ->capture_default_str();
  cmd->add_option("--sigma-rotation", d.sigma_rotation_deg,
                  "rotation white noise, degrees per sqrt(m)")
      ->check(finiteIn(0.0, L::kMaxSigmaRotationDeg))
      ->capture_default_str();
  cmd->callback([args, exit_code] { *exit_code = runPerturb(*args); });
}

}  // namespace omnimapper::apps
