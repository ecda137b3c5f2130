// `omnimapper perturb-odometry LOG -o OUT --seed S`: rewrites a CARMEN log so
// that its odometry drifts like a real wheel odometry, while the scans stay
// as they are. The Radish "corrected" logs store the corrected poses in the
// odometry fields, so a laser pipeline fed with them as odometry has nothing
// to do; with perturbed odometry it has to earn its accuracy, and the
// original log stays the reference (`omnimapper eval LOG est.tum`).
//
// Drift model, per step k between consecutive laser messages (file order),
// with the reference step (dx, dy, dtheta) = P_{k-1}^-1 P_k of the logged
// laser poses and d = |(dx, dy)| metres:
//   translation  (dx, dy) * (1 + scale_error) + N(0, sigma_t^2 d) per axis
//   rotation     dtheta * (1 + rotation_scale_error) + heading_drift * d
//                + N(0, sigma_r^2 d)
// and the perturbed poses are Q_k = Q_{k-1} * step_k from Q_0 = P_0. Each
// laser line gets Q_k as its laser pose and its odometry pose; the log's ODOM
// lines (in another, raw odometry frame) are replaced by one ODOM line with
// Q_k just before each laser line (tv = rv = accel = 0). Every other line is
// copied verbatim. The random numbers come from one std::mt19937_64 seeded
// with --seed, so a seed always gives the same file.
#include <cmath>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include "commands.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/carmen_log.h"
#include "omnimapper/io/text_file.h"

namespace omnimapper::apps {

namespace {

struct PerturbArgs {
  std::string input;
  std::string output;
  unsigned long long seed = 1;
  double scale_error = 0.02;             // fraction
  double rotation_scale_error = 0.01;    // fraction
  double heading_drift_deg_per_m = 0.2;  // deg per metre travelled
  double sigma_translation = 0.01;       // m per sqrt(m)
  double sigma_rotation_deg = 0.2;       // deg per sqrt(m)
};

int runPerturb(const PerturbArgs& a) {
  auto text = io::readWholeFile(a.input);
  if (!text.ok()) {
    std::cerr << "omnimapper perturb-odometry: " << text.error() << "\n";
    return 1;
  }
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  constexpr double kDeg = M_PI / 180.0;
  const io::CarmenLaserGeometry geometry;
  const std::string name = std::filesystem::path(a.input).filename().string();

  std::ostringstream out;
  out << "# omnimapper perturb-odometry " << name << " --seed " << a.seed
      << " --scale-error " << a.scale_error << " --rotation-scale-error "
      << a.rotation_scale_error << " --heading-drift " << a.heading_drift_deg_per_m
      << " --sigma-translation " << a.sigma_translation << " --sigma-rotation "
      << a.sigma_rotation_deg << "\n";
  std::optional<core::Pose2> last_reference, last_perturbed;
  std::size_t lasers = 0, dropped_odom = 0, line_no = 0;
  double path = 0.0;
  std::istringstream in(*text);
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (io::isCarmenComment(line)) {
      out << line << "\n";
      continue;
    }
    auto m = io::parseCarmenLine(line, geometry, name + ":" + std::to_string(line_no) + ": ");
    if (!m.ok()) {
      std::cerr << "omnimapper perturb-odometry: " << m.error() << "\n";
      return 1;
    }
    if (m->type == io::CarmenMessage::Type::kOdom) {
      ++dropped_odom;
      continue;
    }
    if (!m->isLaser()) {
      out << line << "\n";
      continue;
    }
    const core::Pose2 reference = m->laser_pose;
    core::Pose2 perturbed = reference;
    if (last_reference) {
      const core::Pose2 step = last_reference->between(reference);
      const double d = step.translation().norm();
      path += d;
      const double sd = std::sqrt(d);
      const Eigen::Vector2d t = step.translation() * (1.0 + a.scale_error) +
                                a.sigma_translation * sd * Eigen::Vector2d(unit(rng), unit(rng));
      const double th = step.theta() * (1.0 + a.rotation_scale_error) +
                        a.heading_drift_deg_per_m * kDeg * d +
                        a.sigma_rotation_deg * kDeg * sd * unit(rng);
      perturbed = *last_perturbed * core::Pose2(t, th);
    }
    last_reference = reference;
    last_perturbed = perturbed;
    ++lasers;
    io::CarmenMessage odom;
    odom.type = io::CarmenMessage::Type::kOdom;
    odom.tag = "ODOM";
    odom.odom = perturbed;
    odom.ipc_timestamp = m->ipc_timestamp;
    odom.hostname = m->hostname;
    odom.logger_timestamp = m->logger_timestamp;
    out << io::formatCarmenLine(odom) << "\n";
    m->laser_pose = perturbed;
    m->odom = perturbed;
    out << io::formatCarmenLine(*m) << "\n";
  }
  if (lasers == 0) {
    std::cerr << "omnimapper perturb-odometry: " << a.input
              << ": no FLASER, RLASER or ROBOTLASER1 line to perturb\n";
    return 1;
  }
  if (core::Status s = io::writeFileAtomic(a.output, out.str()); !s) {
    std::cerr << "omnimapper perturb-odometry: " << s.message() << "\n";
    return 1;
  }
  const core::Pose2 end_error = last_reference->between(*last_perturbed);
  std::cout << "wrote " << a.output << ": " << lasers << " laser messages over " << path
            << " m with perturbed odometry (" << dropped_odom
            << " original ODOM lines replaced); final pose off by "
            << end_error.translation().norm() << " m, " << std::abs(end_error.theta()) / kDeg
            << " deg\n";
  return 0;
}

}  // namespace

void registerPerturbOdometryCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PerturbArgs>();
  CLI::App* cmd = app.add_subcommand(
      "perturb-odometry",
      "Rewrite a CARMEN log with drifting odometry (scale error, heading drift per metre, "
      "white noise); the scans and the original log (the reference) are unchanged");
  cmd->add_option("log", args->input, "CARMEN log (.log/.clf, plain or gzip)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "output log (plain text)")->required();
  cmd->add_option("--seed", args->seed, "random seed")->capture_default_str();
  cmd->add_option("--scale-error", args->scale_error, "translation scale error (fraction)")
      ->capture_default_str();
  cmd->add_option("--rotation-scale-error", args->rotation_scale_error,
                  "rotation scale error (fraction)")
      ->capture_default_str();
  cmd->add_option("--heading-drift", args->heading_drift_deg_per_m,
                  "heading drift, degrees per metre travelled")
      ->capture_default_str();
  cmd->add_option("--sigma-translation", args->sigma_translation,
                  "translation white noise, m per sqrt(m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--sigma-rotation", args->sigma_rotation_deg,
                  "rotation white noise, degrees per sqrt(m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->callback([args, exit_code] { *exit_code = runPerturb(*args); });
}

}  // namespace omnimapper::apps
