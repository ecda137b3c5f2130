// io::Config: defaults, every section, and the errors (unknown key with key
// path, line and suggestion; wrong type; out of range; missing file; syntax;
// duplicates; reserved plugin parameters).
#include "omnimapper/io/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "test_data.h"

namespace omnimapper::io {
namespace {

using ::testing::HasSubstr;

core::Result<Config> parse(const std::string& text) {
  return parseConfig(text, "test.yaml", "/base");
}

std::string errorOf(const std::string& text) {
  auto c = parse(text);
  EXPECT_FALSE(c.ok()) << "expected an error for:\n" << text;
  return c.ok() ? std::string() : c.error();
}

constexpr const char* kMinimal = "dataset:\n  type: csv_log\n";

TEST(ConfigTest, MinimalConfigGetsTheDocumentedDefaults) {
  auto c = parse(kMinimal);
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->dataset.type, "csv_log");
  EXPECT_EQ(c->dataset.mode, core::ReadMode::kStream);
  EXPECT_EQ(c->dataset.error_policy, OrderPolicy::kFail);
  EXPECT_FALSE(c->dataset.lazy);
  EXPECT_TRUE(c->plugins.empty());
  EXPECT_TRUE(c->sensors.empty());
  EXPECT_EQ(c->output.dir, "omnimapper_output");
  EXPECT_EQ(c->logging.level, "info");
  EXPECT_EQ(c->run.element_errors, ElementErrorPolicy::kFail);
  const core::BackendOptions b;
  EXPECT_EQ(c->backend.mode, b.mode);
  EXPECT_EQ(c->backend.max_iterations, b.max_iterations);
  const core::MapperOptions m;
  EXPECT_EQ(c->mapper.dimension, m.dimension);
  EXPECT_DOUBLE_EQ(c->mapper.max_source_wait_s, m.max_source_wait_s);
  EXPECT_DOUBLE_EQ(c->clock.rate, 1.0);
  EXPECT_FALSE(c->clock.as_fast_as_possible);
}

// Every section with every key set away from its default.
constexpr const char* kEverySection = R"(dataset:
  type: csv_log
  path: data/run1
  mode: window
  start: 10
  end: 20.5
  error_policy: reorder
  lazy: true
  memory_budget_mb: 64
  params: {sensors: [odometry, gps]}
sensors:
  - {id: gps, frame: antenna, extrinsic: [0.5, 0.0, 0.0]}
  - id: lidar
    extrinsic: [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0]
  - id: odometry
plugins:
  - type: odometry
    name: wheel
    sensors: [odometry]
    params:
      translation_sigma_per_metre: 0.1
      noise: {inner: 3}
  - type: gps
    kind: measurement
    sensors: gps
    params:
      sigma: 0.5
      lever_arm: [0.5, 0]
      robust: "huber:1.0"
backend:
  mode: sliding
  solver: dogleg
  linear_solver: dense_qr
  max_iterations: 50
  max_iterations_per_update: 5
  initial_trust_region_radius: 1e4
  function_tolerance: 1e-8
  parameter_tolerance: 1e-9
  gradient_tolerance: 1e-11
  num_threads: 2
  window_size: 30
  relinearize_threshold: 0.02
  activate_loop_span: false
  loop_span_chi2_per_dim: 5
  batch_every: 10
  auto_batch_tolerance: 0.1
  lag: 100
  retain_marginalized_estimates: false
mapper:
  dimension: 2
  commit_delay: 0.5
  time_tolerance: 0.001
  max_source_wait: 2
  null_motion: {sigma_translation: 5, sigma_rotation: 2}
  anchor: {mode: none, sigma_translation: 0.1, sigma_rotation: 0.2}
  initial_pose: [1, 2, 0.5]
  optimize_on_commit: false
  batch_on_finish: false
clock: {rate: 2.5, as_fast_as_possible: true, start_offset: 1.5, max_sleep: 0.1}
output:
  dir: out/run1
  plugins:
    - {type: trajectory, params: {formats: [tum, kitti]}}
    - {type: graph, name: g}
run: {commit_period: 0.25, element_errors: skip}
logging: {level: debug}
)";

// kEverySection's dataset: path made absolute, window, policy, budget, params.
void expectDatasetSection(const Config& c) {
  EXPECT_EQ(c.dataset.path, "/base/data/run1");
  EXPECT_EQ(c.dataset.mode, core::ReadMode::kTimeWindow);
  EXPECT_DOUBLE_EQ(*c.dataset.start_s, 10.0);
  EXPECT_DOUBLE_EQ(*c.dataset.end_s, 20.5);
  const core::ReaderOptions ro = c.dataset.readerOptions();
  EXPECT_EQ(ro.start, core::Timestamp::fromSeconds(10));
  EXPECT_FALSE(ro.load_raw);
  EXPECT_EQ(c.dataset.error_policy, OrderPolicy::kReorder);
  EXPECT_DOUBLE_EQ(c.dataset.memory_budget_mb, 64.0);
  EXPECT_EQ(*c.dataset.params.getString("sensors"), "odometry,gps");
}

// kEverySection's sensors: frames and 2D / 3D / no extrinsics.
void expectSensorsSection(const Config& c) {
  ASSERT_EQ(c.sensors.size(), 3u);
  EXPECT_EQ(c.sensors[0].frame, "antenna");
  ASSERT_TRUE(std::holds_alternative<core::Pose2>(c.sensors[0].extrinsic));
  EXPECT_DOUBLE_EQ(std::get<core::Pose2>(c.sensors[0].extrinsic).x(), 0.5);
  ASSERT_TRUE(std::holds_alternative<core::Pose3>(c.sensors[1].extrinsic));
  EXPECT_DOUBLE_EQ(std::get<core::Pose3>(c.sensors[1].extrinsic).translation().z(), 0.3);
  EXPECT_EQ(c.sensors[2].frame, "odometry");
  EXPECT_TRUE(std::holds_alternative<std::monostate>(c.sensors[2].extrinsic));
}

// kEverySection's plugins: names, kinds, sensors, flattened params and their lines.
void expectPluginsSection(const Config& c) {
  ASSERT_EQ(c.plugins.size(), 2u);
  EXPECT_EQ(c.plugins[0].name, "wheel");
  EXPECT_EQ(c.plugins[0].kind, PluginConfig::Kind::kAuto);
  EXPECT_EQ(c.plugins[0].sensors, std::vector<std::string>{"odometry"});
  EXPECT_DOUBLE_EQ(*c.plugins[0].params.getDouble("translation_sigma_per_metre"), 0.1);
  EXPECT_EQ(*c.plugins[0].params.getInt("noise.inner"), 3);  // nested maps flatten
  EXPECT_EQ(c.plugins[1].name, "gps");                       // defaults to the type
  EXPECT_EQ(c.plugins[1].kind, PluginConfig::Kind::kMeasurement);
  EXPECT_EQ(c.plugins[1].sensors, std::vector<std::string>{"gps"});
  EXPECT_EQ(*c.plugins[1].params.getVector("lever_arm"), (std::vector<double>{0.5, 0.0}));
  EXPECT_EQ(*c.plugins[1].params.getString("robust"), "huber:1.0");
  // Parameter lines are kept for the plugins' own error messages.
  EXPECT_THAT(c.plugins[1].params.describeKey("sigma"),
              HasSubstr("plugins.gps.params.sigma (line 27)"));
}

// kEverySection's backend options.
void expectBackendSection(const Config& c) {
  EXPECT_EQ(c.backend.mode, core::BackendMode::kSliding);
  EXPECT_EQ(c.backend.solver, core::SolverType::kDogleg);
  EXPECT_EQ(c.backend.linear_solver, core::LinearSolver::kDenseQR);
  EXPECT_EQ(c.backend.max_iterations, 50);
  EXPECT_EQ(c.backend.max_iterations_per_update, 5);
  EXPECT_DOUBLE_EQ(c.backend.initial_trust_region_radius, 1e4);
  EXPECT_DOUBLE_EQ(c.backend.function_tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(c.backend.parameter_tolerance, 1e-9);
  EXPECT_DOUBLE_EQ(c.backend.gradient_tolerance, 1e-11);
  EXPECT_EQ(c.backend.num_threads, 2);
  EXPECT_EQ(c.backend.window_size, 30);
  EXPECT_DOUBLE_EQ(c.backend.relinearize_threshold, 0.02);
  EXPECT_FALSE(c.backend.activate_loop_span);
  EXPECT_DOUBLE_EQ(c.backend.loop_span_chi2_per_dim, 5.0);
  EXPECT_EQ(c.backend.batch_every, 10);
  EXPECT_DOUBLE_EQ(c.backend.auto_batch_tolerance, 0.1);
  EXPECT_EQ(c.backend.lag, 100);
  EXPECT_FALSE(c.backend.retain_marginalized_estimates);
}

// kEverySection's mapper options.
void expectMapperSection(const Config& c) {
  EXPECT_EQ(c.mapper.dimension, 2);
  EXPECT_DOUBLE_EQ(c.mapper.commit_delay_s, 0.5);
  EXPECT_EQ(c.mapper.time_tolerance_ns, 1'000'000);
  EXPECT_DOUBLE_EQ(c.mapper.max_source_wait_s, 2.0);
  EXPECT_DOUBLE_EQ(c.mapper.null_motion_sigma_translation, 5.0);
  EXPECT_DOUBLE_EQ(c.mapper.null_motion_sigma_rotation, 2.0);
  EXPECT_EQ(c.mapper.anchor, core::AnchorMode::kNone);
  EXPECT_DOUBLE_EQ(c.mapper.anchor_sigma_rotation, 0.2);
  EXPECT_TRUE(c.mapper.initial_pose2.isApprox(core::Pose2(1, 2, 0.5)));
  EXPECT_FALSE(c.mapper.optimize_on_commit);
  EXPECT_FALSE(c.mapper.batch_on_finish);
}

// kEverySection's clock, output, run and logging sections.
void expectClockOutputRunAndLogging(const Config& c) {
  EXPECT_DOUBLE_EQ(c.clock.rate, 2.5);
  EXPECT_TRUE(c.clock.as_fast_as_possible);
  EXPECT_DOUBLE_EQ(c.clock.start_offset_s, 1.5);
  EXPECT_DOUBLE_EQ(c.clock.max_sleep_s, 0.1);

  EXPECT_EQ(c.output.dir, "out/run1");  // relative to the working directory
  ASSERT_EQ(c.output.plugins.size(), 2u);
  EXPECT_EQ(c.output.plugins[0].kind, PluginConfig::Kind::kOutput);
  EXPECT_EQ(*c.output.plugins[0].params.getString("formats"), "tum,kitti");
  EXPECT_EQ(c.output.plugins[1].name, "g");
  EXPECT_DOUBLE_EQ(c.run.commit_period_s, 0.25);
  EXPECT_EQ(c.run.element_errors, ElementErrorPolicy::kSkip);
  EXPECT_EQ(c.logging.level, "debug");
}

TEST(ConfigTest, EverySectionIsRead) {
  auto c = parse(kEverySection);
  ASSERT_TRUE(c.ok()) << c.error();
  ASSERT_NO_FATAL_FAILURE(expectDatasetSection(*c));
  ASSERT_NO_FATAL_FAILURE(expectSensorsSection(*c));
  ASSERT_NO_FATAL_FAILURE(expectPluginsSection(*c));
  ASSERT_NO_FATAL_FAILURE(expectBackendSection(*c));
  ASSERT_NO_FATAL_FAILURE(expectMapperSection(*c));
  ASSERT_NO_FATAL_FAILURE(expectClockOutputRunAndLogging(*c));
}

TEST(ConfigTest, UnknownKeyNamesPathLineAndSuggestion) {
  const std::string e =
      errorOf("dataset:\n  type: csv_log\nmapper:\n  dimension: 2\n  comit_delay: 1\n");
  EXPECT_THAT(e, HasSubstr("test.yaml:5:3: mapper.comit_delay: unknown key")) << e;
  EXPECT_THAT(e, HasSubstr("did you mean 'commit_delay'?")) << e;

  const std::string nested =
      errorOf("dataset: {type: csv_log}\nmapper:\n  anchor:\n    sigma_rotaton: 1\n");
  EXPECT_THAT(nested, HasSubstr("test.yaml:4:5: mapper.anchor.sigma_rotaton: unknown key"));
  EXPECT_THAT(nested, HasSubstr("did you mean 'sigma_rotation'?"));

  const std::string top = errorOf("dataset: {type: csv_log}\nbakend: {mode: batch}\n");
  EXPECT_THAT(top, HasSubstr("test.yaml:2:1: bakend: unknown key; did you mean 'backend'?"));

  const std::string in_list =
      errorOf("dataset: {type: csv_log}\nplugins:\n  - type: gps\n    sensor: [gps]\n");
  EXPECT_THAT(in_list,
              HasSubstr("test.yaml:4:5: plugins[0].sensor: unknown key; did you mean 'sensors'?"));

  // Nothing close: no suggestion, but the known keys are listed.
  const std::string far = errorOf("dataset: {type: csv_log}\nclock: {zzzzzzzz: 1}\n");
  EXPECT_THAT(far, HasSubstr("clock.zzzzzzzz: unknown key (known keys: rate"));
}

TEST(ConfigTest, WrongTypeNamesKeyLineAndWhatWasFound) {
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nclock:\n  rate: fast\n"),
              HasSubstr("test.yaml:3:9: clock.rate: expected a number, got the string 'fast'"));
  EXPECT_THAT(
      errorOf("dataset: {type: csv_log}\nbackend:\n  max_iterations: 2.5\n"),
      HasSubstr("test.yaml:3:19: backend.max_iterations: expected an integer, got the number 2.5"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nmapper: {batch_on_finish: yes}\n"),
              HasSubstr("mapper.batch_on_finish: expected true or false, got the string 'yes'"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nclock:\n  rate: \"2\"\n"),
              HasSubstr("clock.rate: expected a number, got the string '2'"));  // quoted = text
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nmapper: 3\n"),
              HasSubstr("test.yaml:2:9: mapper: expected a map of keys, got the number 3"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nsensors:\n  - {id: gps, extrinsic: [1, 2]}\n"),
              HasSubstr("sensors[0].extrinsic: expected a list of 3 or 7 numbers, got 2 numbers"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nbackend: {mode: batchh}\n"),
              HasSubstr("backend.mode: unknown value 'batchh'; did you mean 'batch'?"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nplugins: {type: gps}\n"),
              HasSubstr("test.yaml:2:10: plugins: expected a list"));
}

TEST(ConfigTest, OutOfRangeNamesKeyLineAndRange) {
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nclock:\n  rate: 0\n"),
              HasSubstr("test.yaml:3:9: clock.rate: value 0 is out of range (0, 1e+06]"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nmapper:\n  dimension: 4\n"),
              HasSubstr("test.yaml:3:14: mapper.dimension: value 4 is out of range [2, 3]"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nbackend: {lag: 1}\n"),
              HasSubstr("backend.lag: value 1 is out of range [2, 10000000]"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nmapper:\n  null_motion: {sigma_rotation: -1}\n"),
              HasSubstr("mapper.null_motion.sigma_rotation: value -1 is out of range (0, 1e+06]"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nbackend: {function_tolerance: .nan}\n"),
              HasSubstr("backend.function_tolerance: value .nan is out of range (0, 1)"));
  EXPECT_THAT(errorOf("dataset:\n  type: csv_log\n  mode: window\n  start: 5\n  end: 1\n"),
              HasSubstr("test.yaml:5:8: dataset.end: window end"));
  EXPECT_THAT(errorOf("dataset:\n  type: csv_log\n  start: 5\n"),
              HasSubstr("dataset.start: only used with 'mode: window'"));
  EXPECT_THAT(
      errorOf(
          "dataset: {type: csv_log}\nsensors:\n  - {id: a, extrinsic: [0, 0, 0, 0, 0, 0, 2]}\n"),
      HasSubstr("sensors[0].extrinsic: quaternion (qx, qy, qz, qw) has norm 2"));
}

TEST(ConfigTest, MissingAndMalformedInput) {
  auto missing = loadConfig("/nonexistent/folder/run.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.error(),
              HasSubstr("cannot read config '/nonexistent/folder/run.yaml': no such file"));

  EXPECT_THAT(errorOf(""), HasSubstr("test.yaml: the config is empty"));
  EXPECT_THAT(errorOf("mapper: {dimension: 2}\n"),
              HasSubstr("test.yaml:1:1: dataset: missing required key"));
  EXPECT_THAT(errorOf("dataset: {path: x}\n"), HasSubstr("dataset.type: missing required key"));
  EXPECT_THAT(errorOf("dataset:\n  type: [unclosed\n"), HasSubstr("YAML syntax error"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nclock: {rate: 1}\nclock: {rate: 2}\n"),
              HasSubstr("test.yaml:3:1: clock: duplicate key"));
}

TEST(ConfigTest, PluginEntriesAreChecked) {
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nplugins:\n  - {name: x}\n"),
              HasSubstr("plugins[0].type: missing required key"));
  EXPECT_THAT(
      errorOf("dataset: {type: csv_log}\nplugins:\n  - {type: gps}\n  - {type: gps}\n"),
      HasSubstr("test.yaml:4:5: plugins[1].name: plugin name 'gps' is already used at line 3"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nplugins:\n  - {type: gps, kind: output}\n"),
              HasSubstr("plugins[0].kind: unknown value 'output'"));
  EXPECT_THAT(
      errorOf("dataset: {type: csv_log}\nplugins:\n  - type: gps\n    params: {sensors: [a]}\n"),
      HasSubstr("plugins[0].params.sensors: reserved parameter, set by the runner"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\noutput:\n  plugins:\n    - {type: graph, params: "
                      "{output_dir: x}}\n"),
              HasSubstr("output.plugins[0].params.output_dir: reserved parameter"));
  EXPECT_THAT(
      errorOf("dataset: {type: csv_log}\nplugins:\n  - type: gps\n    params: {lever: [1, a]}\n"),
      HasSubstr("plugins[0].params.lever: a list must hold only numbers or only names"));
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nplugins:\n  - type: gps\n    params: {sigma: }\n"),
              HasSubstr("plugins[0].params.sigma: no value given"));
  // Output and pose/measurement names share one namespace.
  EXPECT_THAT(errorOf("dataset: {type: csv_log}\nplugins: [{type: gps}]\n"
                      "output: {plugins: [{type: graph, name: gps}]}\n"),
              HasSubstr("plugin name 'gps' is used twice"));
}

TEST(ConfigTest, PlainScalarsAreTypedTheYaml12Way) {
  auto c = parse(
      "dataset: {type: csv_log}\nplugins:\n  - type: x\n    params:\n      i: 3\n      d: 3.0\n"
      "      e: 1e-3\n      b: true\n      s: yes\n      q: \"12\"\n      neg: -4\n"
      "      word: infrared\n      empty_list: []\n");
  ASSERT_TRUE(c.ok()) << c.error();
  const core::ParameterMap& p = c->plugins[0].params;
  EXPECT_EQ(*p.getInt("i"), 3);
  EXPECT_DOUBLE_EQ(*p.getDouble("i"), 3.0);  // ints are accepted as doubles
  EXPECT_FALSE(p.getInt("d").ok());
  EXPECT_DOUBLE_EQ(*p.getDouble("e"), 1e-3);
  EXPECT_TRUE(*p.getBool("b"));
  EXPECT_EQ(*p.getString("s"), "yes");
  EXPECT_EQ(*p.getString("q"), "12");
  EXPECT_EQ(*p.getInt("neg"), -4);
  EXPECT_EQ(*p.getString("word"), "infrared");
  EXPECT_TRUE(p.getVector("empty_list")->empty());
}

TEST(ConfigTest, LoadConfigResolvesDatasetPathAgainstTheConfigFolder) {
  const auto dir = omnimapper::testing::scratchDir("config_load");
  std::ofstream(dir / "run.yaml") << "dataset:\n  type: csv_log\n  path: ../data\n";
  auto c = loadConfig(dir / "run.yaml");
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->dataset.path, (dir / "../data").lexically_normal());
  EXPECT_EQ(c->file, dir / "run.yaml");
  // Absolute paths are kept.
  std::ofstream(dir / "abs.yaml") << "dataset:\n  type: csv_log\n  path: /data/x\n";
  EXPECT_EQ(loadConfig(dir / "abs.yaml")->dataset.path, "/data/x");
  // Errors carry the file path.
  std::ofstream(dir / "bad.yaml") << "dataset:\n  type: csv_log\n  lazzy: true\n";
  auto bad = loadConfig(dir / "bad.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.error(), HasSubstr((dir / "bad.yaml").string() +
                                     ":3:3: dataset.lazzy: unknown key; did you mean 'lazy'?"));
}

TEST(ConfigTest, ValidateCatchesBadOverrides) {
  auto c = parse(kMinimal);
  ASSERT_TRUE(c.ok());
  Config config = *c;
  config.clock.rate = -1.0;
  EXPECT_FALSE(config.validate().ok());
  config = *c;
  config.dataset.mode = core::ReadMode::kTimeWindow;
  config.dataset.start_s = 5.0;
  config.dataset.end_s = 1.0;
  EXPECT_THAT(config.validate().message(), HasSubstr("before start"));
}

TEST(ConfigTest, DatasetsListMergesSeveralDatasets) {
  auto c = parse(
      "datasets:\n"
      "  - {type: euroc, path: a, mode: window, start: 1, end: 2, lazy: true}\n"
      "  - {type: csv_log, path: b, error_policy: skip, params: {sensors: [gnss]}}\n");
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->dataset.type, "euroc");
  EXPECT_EQ(c->dataset.path, "/base/a");
  EXPECT_TRUE(c->dataset.lazy);
  ASSERT_EQ(c->extra_datasets.size(), 1u);
  EXPECT_EQ(c->extra_datasets[0].type, "csv_log");
  EXPECT_EQ(c->extra_datasets[0].path, "/base/b");
  EXPECT_EQ(c->extra_datasets[0].error_policy, OrderPolicy::kSkip);
  auto sensors = c->extra_datasets[0].params.getString("sensors");
  ASSERT_TRUE(sensors.ok()) << sensors.error();
  EXPECT_EQ(*sensors, "gnss");
  // formatConfig writes them back as the same list.
  auto again = parseConfig(formatConfig(*c), "again.yaml");
  ASSERT_TRUE(again.ok()) << again.error() << "\n" << formatConfig(*c);
  ASSERT_EQ(again->extra_datasets.size(), 1u);
  EXPECT_EQ(again->extra_datasets[0].path, "/base/b");
  EXPECT_EQ(again->dataset.end_s, 2.0);

  EXPECT_THAT(errorOf("dataset: {type: a}\ndatasets: [{type: b}]\n"), HasSubstr("not both"));
  EXPECT_THAT(errorOf("datasets: [{type: a}, {type: b, mode: window}]\n"),
              HasSubstr("only datasets[0] sets the stream's mode"));
  EXPECT_THAT(errorOf("datasets: []\n"), HasSubstr("non-empty list"));
  EXPECT_THAT(errorOf("datasets: [{type: a}, {path: b}]\n"), HasSubstr("type"));
  EXPECT_THAT(errorOf("datasets: [{type: a}, {type: b, zz_unknown: 1}]\n"),
              HasSubstr("datasets[1].zz_unknown"));
}

// docs/config.md must list every key the parser knows (the parser names its
// known keys in the unknown-key error, so the list here cannot go stale).
TEST(ConfigTest, DocsListEveryKey) {
  std::ifstream in(std::string(OMNIMAPPER_SOURCE_DIR) + "/docs/config.md");
  ASSERT_TRUE(in) << "docs/config.md not found";
  const std::string docs((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  struct Section {
    const char* yaml;    // a config with an unknown key in the section
    const char* prefix;  // how docs/config.md writes the section's keys
  };
  const Section sections[] = {
      {"dataset: {type: csv_log}\nzz_unknown: 1\n", ""},
      {"dataset: {type: csv_log, zz_unknown: 1}\n", ""},
      {"dataset: {type: csv_log}\nsensors: [{id: a, zz_unknown: 1}]\n", ""},
      {"dataset: {type: csv_log}\nplugins: [{type: a, zz_unknown: 1}]\n", ""},
      {"dataset: {type: csv_log}\nbackend: {zz_unknown: 1}\n", ""},
      {"dataset: {type: csv_log}\nmapper: {zz_unknown: 1}\n", ""},
      {"dataset: {type: csv_log}\nmapper: {null_motion: {zz_unknown: 1}}\n", "null_motion."},
      {"dataset: {type: csv_log}\nmapper: {anchor: {zz_unknown: 1}}\n", "anchor."},
      {"dataset: {type: csv_log}\nclock: {zz_unknown: 1}\n", ""},
      {"dataset: {type: csv_log}\noutput: {zz_unknown: 1}\n", ""},
      {"dataset: {type: csv_log}\noutput: {plugins: [{type: a, zz_unknown: 1}]}\n", ""},
      {"dataset: {type: csv_log}\nrun: {zz_unknown: 1}\n", ""},
      {"dataset: {type: csv_log}\nlogging: {zz_unknown: 1}\n", ""},
  };
  std::size_t checked = 0;
  for (const Section& section : sections) {
    const std::string e = errorOf(section.yaml);
    const auto start = e.find("(known keys: ");
    ASSERT_NE(start, std::string::npos) << e;
    std::string list = e.substr(start + 13, e.find(')', start) - start - 13);
    std::size_t pos = 0;
    while (pos < list.size()) {
      const std::size_t comma = list.find(", ", pos);
      const std::string key =
          list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      EXPECT_NE(docs.find("`" + std::string(section.prefix) + key), std::string::npos)
          << "docs/config.md does not document `" << section.prefix << key << "`";
      ++checked;
      if (comma == std::string::npos) break;
      pos = comma + 2;
    }
  }
  EXPECT_GT(checked, 60u);
}

}  // namespace
}  // namespace omnimapper::io
