// Issue 14, part 1: every reproduction of the hostile-input sweep as a
// regression test, through the libraries (the CLI-only cases are in
// reliability_cli_test.cpp). Each test is named after its case. The data are
// generated here (the simulator, small hand-written files), so these are unit
// tests; the real Intel log is in the dataset-label CLI test.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "omnimapper/core/data/clock.h"
#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/mapper/mapper_options.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/io/pcd_header.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/plugins/carmen_reader.h"
#include "omnimapper/plugins/occupancy_grid.h"
#include "omnimapper/plugins/scan_matching_2d.h"
#include "omnimapper/runner/optimize_graph.h"
#include "omnimapper/runner/run_mapping.h"
#include "omnimapper/sim/manhattan_graph.h"
#include "omnimapper/sim/odometry_drift.h"
#include "omnimapper/sim/sim_config.h"
#include "omnimapper/sim/simulator.h"
#include "test_data.h"
#include "text_file_util.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using omnimapper::testing::linesOf;
using omnimapper::testing::slurp;

// No number in a message should be printed with hundreds of digits.
void expectShortNumbers(const std::string& message) {
  std::size_t run = 0, longest = 0;
  for (char c : message) {
    run = std::isdigit(static_cast<unsigned char>(c)) ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  EXPECT_LT(longest, 20u) << message;
}

// A simulated office CARMEN log (laser + odometry), `seconds` long.
fs::path simulatedCarmenLog(const fs::path& dir, double seconds) {
  sim::SimConfig c;
  c.world = "office";
  c.sensors = {"laser2d", "odometry"};
  c.trajectory.duration_s = seconds;
  const auto r = sim::simulate(c, dir / "sim");
  EXPECT_TRUE(r.ok()) << r.error();
  return dir / "sim" / "carmen" / "sim.log";
}

// The log with the odometry x (odom_x) of the `k`-th FLASER line set to
// `value`; returns the 1-based line number it changed.
std::size_t corruptOdomX(const fs::path& log, int k, const std::string& value) {
  std::vector<std::string> lines = linesOf(slurp(log));
  std::size_t changed = 0;
  int seen = 0;
  for (std::size_t i = 0; i < lines.size() && changed == 0; ++i) {
    if (lines[i].rfind("FLASER ", 0) != 0 || ++seen != k) continue;
    std::istringstream in(lines[i]);
    std::vector<std::string> f;
    for (std::string t; in >> t;) f.push_back(t);
    const std::size_t n = std::stoul(f[1]);
    f[2 + n + 3] = value;  // tag n r_1..r_n x y theta odom_x ...
    std::string joined;
    for (const std::string& t : f) joined += (joined.empty() ? "" : " ") + t;
    lines[i] = joined;
    changed = i + 1;
  }
  std::ofstream out(log);
  for (const std::string& l : lines) out << l << "\n";
  return changed;
}

std::string laserConfig(const fs::path& log, const fs::path& out, const std::string& policy,
                        const std::string& reader_params = "") {
  return "dataset:\n  type: carmen\n  path: " + log.string() + "\n  error_policy: " + policy +
         "\n  params: {sensors: \"flaser,flaser_odom\"" + reader_params +
         "}\n"
         "plugins:\n"
         "  - {type: odometry, name: odom, sensors: [flaser_odom]}\n"
         "  - {type: scan_matcher_2d, name: laser, sensors: [flaser], params: {max_range: 30.0, "
         "loop_thread: false}}\n"
         "mapper: {dimension: 2}\nbackend: {mode: sliding}\nclock: {as_fast_as_possible: true}\n"
         "output:\n  dir: " +
         out.string() +
         "\n  plugins:\n    - {type: trajectory, name: trajectory, params: {formats: [tum]}}\n"
         "    - {type: occupancy_grid, name: grid}\n";
}

core::Result<runner::RunSummary> runText(const std::string& yaml) {
  auto config = io::parseConfig(yaml, "test.yaml");
  if (!config.ok()) return config.status();
  core::PluginRegistry registry;
  if (core::Status s = plugins::registerBuiltinPlugins(registry); !s) return s;
  return runner::runMapping(*config, registry);
}

// ---- 1. a CARMEN odometry outlier ----------------------------------------------------

TEST(Reliability, CarmenOdomOutlierDoesNotExplodeMemory) {
  const fs::path dir = testing::scratchDir("rel_carmen_outlier");
  const fs::path log = simulatedCarmenLog(dir, 20.0);
  for (const std::string value : {"1e4", "3000", "1e308"}) {
    SCOPED_TRACE(value);
    fs::copy_file(log, dir / "bad.log", fs::copy_options::overwrite_existing);
    const std::size_t line = corruptOdomX(dir / "bad.log", 40, value);
    ASSERT_GT(line, 0u);
    // error_policy fail: an error naming the file and line, before anything runs.
    auto failed = runText(laserConfig(dir / "bad.log", dir / "out_fail", "fail"));
    ASSERT_FALSE(failed.ok());
    EXPECT_THAT(failed.error(), HasSubstr("bad.log:" + std::to_string(line) + ": FLASER odometry"));
    EXPECT_THAT(failed.error(), HasSubstr("max_odom_jump"));
    expectShortNumbers(failed.error());
    // error_policy skip: the line is dropped and counted; the map stays small.
    auto skipped = runText(laserConfig(dir / "bad.log", dir / "out_skip", "skip"));
    ASSERT_TRUE(skipped.ok()) << skipped.error();
    EXPECT_TRUE(skipped->status.ok()) << skipped->status.message();
    EXPECT_EQ(skipped->input_skipped.at("odometry jump"), 1u);
    EXPECT_THAT(runner::formatSummary(*skipped), HasSubstr("1 odometry jump"));
    ASSERT_TRUE(skipped->peak_memory_kb);
    EXPECT_LT(*skipped->peak_memory_kb, 1024u * 1024u);  // < 1 GiB
  }
}

// With the reader's check off, the scan matcher ignores the implausible step
// and its search grids stay within their cell budget.
TEST(Reliability, CarmenOdomOutlierWithoutReaderCheckStaysBounded) {
  const fs::path dir = testing::scratchDir("rel_carmen_outlier_nocheck");
  const fs::path log = simulatedCarmenLog(dir, 20.0);
  corruptOdomX(log, 40, "1e4");
  auto run = runText(laserConfig(log, dir / "out", "fail", ", max_odom_jump: 0"));
  ASSERT_TRUE(run.ok()) << run.error();
  ASSERT_TRUE(run->peak_memory_kb);
  EXPECT_LT(*run->peak_memory_kb, 1024u * 1024u);
  // Whatever the outlier did to the estimate, the run ends with a result or a clear error.
  if (!run->status.ok()) expectShortNumbers(run->status.message());
}

TEST(Reliability, CorrelativeGridStaysWithinItsCellBudget) {
  plugins::scan2d::Points reference;
  for (int i = 0; i < 200; ++i) {
    reference.emplace_back(0.05 * i - 5.0, 2.0);  // a wall 2 m ahead
    reference.emplace_back(2.0, 0.05 * i - 5.0);
  }
  plugins::scan2d::CorrelativeOptions o;
  const plugins::scan2d::CorrelativeGrid normal(reference, o, 0.5);
  EXPECT_FALSE(normal.clipped());
  for (double far : {1e4, 1e308}) {
    plugins::scan2d::Points with_outlier = reference;
    with_outlier.emplace_back(far, far);
    const std::size_t budget = 1u << 20;
    const plugins::scan2d::CorrelativeGrid grid(with_outlier, o, 0.5, budget);
    EXPECT_TRUE(grid.clipped());
    // The part near the origin still holds the reference.
    EXPECT_GT(grid.fine(Eigen::Vector2d(0.0, 2.0)), 0.9);
    EXPECT_EQ(grid.fine(Eigen::Vector2d(far, far)), 0.0);
  }
}

TEST(Reliability, OccupancyGridBudgetErrorIsShort) {
  auto grid = plugins::OccupancyGrid::covering(Eigen::Vector2d(0, 0), Eigen::Vector2d(1e4, 1e4),
                                               0.05, 1.0, 1'000'000);
  ASSERT_FALSE(grid.ok());
  EXPECT_THAT(grid.error(), HasSubstr("more than max_cells (1000000)"));
  expectShortNumbers(grid.error());
  EXPECT_TRUE(plugins::OccupancyGrid::covering(Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 10), 0.05,
                                               1.0, 1'000'000)
                  .ok());
}

// ---- 2. absurd values in graph files, perturb-odometry options ------------------------

TEST(Reliability, GraphVertexAt1e308IsRejectedWithFileLine) {
  auto g = io::parseGraph(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1e308 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "big.g2o");
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("big.g2o:2: VERTEX_SE2 field 'x' is 1e+308"));
  EXPECT_THAT(g.error(), HasSubstr("--max-abs-pose"));
  io::GraphReadOptions loose;
  loose.max_abs_pose = 1e300;
  loose.max_abs_information = 1e300;
  EXPECT_FALSE(io::parseGraph("VERTEX_SE2 0 1e301 0 0\n", "big.g2o", loose).ok());
}

TEST(Reliability, GraphHugeInformationIsRejectedWithFileLine) {
  auto g = io::parseGraph(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 1e308 0 0 1e308 0 1e308\n",
      "info.g2o");
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("info.g2o:3: EDGE_SE2 field 'I11' is 1e+308"));
  expectShortNumbers(g.error());
}

TEST(Reliability, PerturbOdometryRejectsNonFiniteAndAbsurdOptions) {
  struct Case {
    double sim::OdometryDriftOptions::*field;
    double value;
    const char* name;
  };
  const Case cases[] = {
      {&sim::OdometryDriftOptions::scale_error, std::nan(""), "scale_error"},
      {&sim::OdometryDriftOptions::scale_error, 1e308, "scale_error"},
      {&sim::OdometryDriftOptions::heading_drift_deg_per_m, INFINITY, "heading_drift_deg_per_m"},
      {&sim::OdometryDriftOptions::sigma_translation, -1.0, "sigma_translation"}};
  for (const Case& c : cases) {
    sim::OdometryDriftOptions o;
    o.*c.field = c.value;
    const core::Status s = o.validate();
    ASSERT_FALSE(s.ok()) << c.name << " " << c.value;
    EXPECT_THAT(s.message(), HasSubstr(c.name));
    expectShortNumbers(s.message());
    EXPECT_FALSE(sim::perturbCarmenLog("ODOM 0 0 0 0 0 0 1 host 1\n", "x.log", o).ok());
  }
  EXPECT_TRUE(sim::OdometryDriftOptions().validate().ok());
}

// ---- 3. messages ---------------------------------------------------------------------

TEST(Reliability, RangeErrorsPrintShortNumbers) {
  core::PlaybackOptions clock;
  clock.rate = 1e308;
  EXPECT_THAT(clock.validate().message(), HasSubstr("1e+308"));
  expectShortNumbers(clock.validate().message());
  core::MapperOptions mapper;
  mapper.commit_delay_s = 1e308;
  expectShortNumbers(mapper.validate().message());
  core::BackendOptions backend;
  backend.initial_trust_region_radius = 1e308;
  expectShortNumbers(backend.validate().message());
}

TEST(Reliability, NonPdHintNamesTheCliFlag) {
  auto g = io::parseGraph(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nEDGE_SE2 0 1 1 0 0 1 2 0 1 0 1\n", "npd.g2o");
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("--repair-information"));
}

TEST(Reliability, HugePcdPointCountIsAClearError) {
  const fs::path dir = testing::scratchDir("rel_pcd");
  const fs::path pcd = dir / "huge.pcd";
  std::ofstream(pcd) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                        "COUNT 1 1 1\nWIDTH 4000000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                        "POINTS 4000000000\nDATA ascii\n1 2 3\n";
  const core::Status s = io::checkPcdPointCount(pcd);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("huge.pcd: the header declares 4000000000 points"));
  std::ofstream(dir / "ok.pcd")
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
         "POINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_TRUE(io::checkPcdPointCount(dir / "ok.pcd").ok());
}

TEST(Reliability, AllMaxRangeLogSaysNoUsableLaserReturns) {
  const fs::path dir = testing::scratchDir("rel_max_range");
  std::string log = "PARAM robot_front_laser_max 30 0.0 host 0.0\n";
  for (int k = 0; k < 30; ++k) {
    std::string line = "FLASER 180";
    for (int i = 0; i < 180; ++i) line += " 30.0";
    const std::string x = std::to_string(0.1 * k), t = std::to_string(1.0 + 0.1 * k);
    line += " " + x + " 0 0 " + x + " 0 0 " + t + " host " + t;
    log += line + "\n";
  }
  std::ofstream(dir / "max.log") << log;
  auto run = runText(laserConfig(dir / "max.log", dir / "out", "fail"));
  ASSERT_TRUE(run.ok()) << run.error();
  ASSERT_FALSE(run->status.ok());
  // The output plugin's error (in the log) and the status name the cause.
  EXPECT_THAT(run->status.message(), HasSubstr("output plugin call"));
}

// ---- 4. silent acceptance ------------------------------------------------------------

TEST(Reliability, EdgeToUndeclaredVertexIsAnError) {
  auto g = io::parseGraph(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 1 7 1 0 0 1 0 0 1 0 1\n",
      "typo.g2o");
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("typo.g2o:4: an edge names vertex 7, which no VERTEX record"));
  // A file of edges only is still an edges-only graph.
  auto edges_only = io::parseGraph("EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "edges.g2o");
  ASSERT_TRUE(edges_only.ok()) << edges_only.error();
  EXPECT_EQ(edges_only->edges.size(), 1u);
}

TEST(Reliability, DisconnectedGraphFailsTheSameInBatchAndInit) {
  auto g = io::parseGraph(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 2 5 0 0\nVERTEX_SE2 3 6 0 0\n"
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n",
      "split.g2o");
  ASSERT_TRUE(g.ok()) << g.error();
  for (runner::OptimizeMode mode :
       {runner::OptimizeMode::kBatch, runner::OptimizeMode::kIncremental}) {
    for (runner::InitialGuess init :
         {runner::InitialGuess::kAuto, runner::InitialGuess::kSpanningTree,
          runner::InitialGuess::kChordal}) {
      runner::OptimizeOptions o;
      o.mode = mode;
      o.init = init;
      auto r = runner::optimizeGraph(*g, o);
      ASSERT_FALSE(r.ok());
      EXPECT_THAT(r.error(), HasSubstr("the graph is not connected: 2 separate pieces (vertex 2"));
    }
  }
}

TEST(Reliability, QuaternionNormSameToleranceInOptimizeAndEval) {
  const std::string vertex = "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 ";
  const std::string tum = "1.0 0 0 0 0 0 0 ";
  for (const auto& [qw, ok] : {std::pair<const char*, bool>{"13", false},
                               {"10", false},
                               {"1.005", true},
                               {"0.995", true}}) {
    SCOPED_TRACE(qw);
    const auto graph = io::parseGraph(vertex + qw + "\n", "q.g2o");
    const auto traj = io::parseTrajectory(tum + qw + "\n", "q.tum");
    EXPECT_EQ(graph.ok(), ok) << (graph.ok() ? "" : graph.error());
    EXPECT_EQ(traj.ok(), ok) << (traj.ok() ? "" : traj.error());
    if (!ok) {
      EXPECT_THAT(graph.error(), HasSubstr("quaternion norm is"));
      EXPECT_THAT(traj.error(), HasSubstr("quaternion norm is"));
    }
  }
}

TEST(Reliability, SimulateEmptySensorsIsAnError) {
  for (const char* sensors : {"", ",", " , "}) {
    sim::SimConfig c;
    sim::SimOverrides o;
    o.sensors = sensors;
    const core::Status s = sim::applyOverrides(o, &c);
    ASSERT_FALSE(s.ok()) << "'" << sensors << "'";
    EXPECT_THAT(s.message(), HasSubstr("names no sensor"));
  }
  sim::SimConfig c;
  sim::SimOverrides none;  // not given: the defaults stay
  EXPECT_TRUE(sim::applyOverrides(none, &c).ok());
  EXPECT_EQ(c.sensors, (std::vector<std::string>{"laser2d", "odometry"}));
}

TEST(Reliability, IterationCapGivesAWarning) {
  sim::ManhattanGraphOptions mo;
  mo.poses = 300;
  mo.sigma_theta = 0.05;
  const auto graph = sim::generateManhattanGraph(mo);
  ASSERT_TRUE(graph.ok());
  runner::OptimizeOptions capped;
  capped.backend.max_iterations = 1;
  auto r = runner::optimizeGraph(graph->graph, capped);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_THAT(r->warnings[0], HasSubstr("iteration cap (1)"));
  EXPECT_THAT(runner::formatReport(*r),
              HasSubstr("warning         the solver hit the iteration cap"));
  EXPECT_THAT(runner::toJson(*r).value(), HasSubstr("\"warnings\":[\"the solver hit"));
  auto full = runner::optimizeGraph(graph->graph, runner::OptimizeOptions());
  ASSERT_TRUE(full.ok()) << full.error();
  EXPECT_TRUE(full->warnings.empty());
  EXPECT_THAT(runner::toJson(*full).value(), HasSubstr("\"warnings\":[]"));
}

// ---- 5. faults -----------------------------------------------------------------------

TEST(Reliability, KillDuringOutputLeavesNoDebrisAfterNextRun) {
  const fs::path dir = testing::scratchDir("rel_stale_tmp");
  // A pid above pid_max never runs; our own pid and our parent's do.
  const std::string dead = "map.pgm.tmp.2147483600.0";
  const std::string mine = "map.pgm.tmp." + std::to_string(::getpid()) + ".7";
  const std::string parent = "map.pgm.tmp." + std::to_string(::getppid()) + ".3";
  for (const std::string& name : {dead, mine, parent, std::string("notes.tmp.txt")}) {
    std::ofstream(dir / name) << "partial";
  }
  EXPECT_EQ(io::removeStaleTemporaries(dir), 1u);
  EXPECT_FALSE(fs::exists(dir / dead));
  EXPECT_TRUE(fs::exists(dir / mine));
  EXPECT_TRUE(fs::exists(dir / parent));
  EXPECT_TRUE(fs::exists(dir / "notes.tmp.txt"));
}

TEST(Reliability, OutputFolderNeverMixesTwoRuns) {
  const fs::path dir = testing::scratchDir("rel_manifest");
  const fs::path log = simulatedCarmenLog(dir, 10.0);
  const fs::path out = dir / "out";
  // A killed writer's temporary, and a file of the user's.
  fs::create_directories(out);
  std::ofstream(out / "trajectory.tum.tmp.2147483600.0") << "partial";
  std::ofstream(out / "notes.txt") << "mine";
  std::string first = laserConfig(log, out, "fail");
  auto a = runText(first);
  ASSERT_TRUE(a.ok()) << a.error();
  ASSERT_TRUE(a->status.ok()) << a->status.message();
  EXPECT_FALSE(fs::exists(out / "trajectory.tum.tmp.2147483600.0"));
  const std::string manifest_a = slurp(out / io::kManifestName);
  EXPECT_THAT(manifest_a, HasSubstr("\ttrajectory.tum\n"));
  EXPECT_THAT(manifest_a, HasSubstr("\tmap.pgm\n"));
  EXPECT_THAT(manifest_a, Not(HasSubstr("notes.txt")));
  // A second run with other outputs: the first run's files go, the user's stay.
  std::string second = first;
  second.replace(second.find("    - {type: occupancy_grid, name: grid}\n"),
                 std::string("    - {type: occupancy_grid, name: grid}\n").size(), "");
  second.replace(second.find("name: trajectory, params: {formats: [tum]}"),
                 std::string("name: trajectory, params: {formats: [tum]}").size(),
                 "name: trajectory, params: {formats: [tum], basename: second}");
  auto b = runText(second);
  ASSERT_TRUE(b.ok()) << b.error();
  EXPECT_FALSE(fs::exists(out / "map.pgm"));
  EXPECT_FALSE(fs::exists(out / "trajectory.tum"));
  EXPECT_TRUE(fs::exists(out / "second.tum"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  const std::string manifest_b = slurp(out / io::kManifestName);
  EXPECT_THAT(manifest_b, HasSubstr("\tsecond.tum\n"));
  EXPECT_THAT(manifest_b, Not(HasSubstr("map.pgm")));
}

// ---- 6. unbounded work ---------------------------------------------------------------

TEST(Reliability, GenerateGraphRefusesMoreThanTheAdvertisedMaximum) {
  sim::ManhattanGraphOptions o;
  o.poses = sim::ManhattanGraphOptions::kMaxPoses + 1;
  const auto g = sim::generateManhattanGraph(o);
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error(), HasSubstr("poses must be at most"));
}

TEST(Reliability, SimulateDayLongRunIsRefusedUpFront) {
  const fs::path dir = testing::scratchDir("rel_sim_day");
  sim::SimConfig c;
  c.trajectory.duration_s = 86400.0;
  const auto r = sim::simulate(c, dir / "out");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("more than the limit of 1024 MiB"));
  EXPECT_THAT(r.error(), HasSubstr("--duration"));
  EXPECT_FALSE(fs::exists(dir / "out" / "carmen" / "sim.log"));
  c.trajectory.duration_s = 5.0;
  EXPECT_TRUE(sim::simulate(c, dir / "short").ok());
}

}  // namespace
}  // namespace omnimapper
