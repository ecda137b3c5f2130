// Dataset tests over ../shared/data/posegraph: every g2o/TORO file loads with the vertex and
// edge counts of MANIFEST.md section 1, the chi2 at each file's own initial guess matches the
// "initial chi2" column of posegraph/REFERENCE.md (g2o's own evaluation) to 1e-4 relative,
// which checks the information parsing and the factor errors together, and the
// initialisations run on the real graphs. Skipped when the data folder is missing.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <map>
#include <string>

#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/io/graph_file.h"
#include "test_data.h"

namespace omnimapper::io {
namespace {

struct DatasetInfo {
  const char* file;
  int dimension;
  int vertices;  ///< distinct vertex ids (-1: not given by the MANIFEST)
  int edges;
  bool has_guess;       ///< VERTEX records for every vertex
  double initial_chi2;  ///< REFERENCE.md "initial chi2" (0: none)
};

const DatasetInfo kDatasets[] = {
    {"intel.g2o", 2, 1728, 2512, true, 551.736},
    {"manhattan.g2o", 2, 3500, 5453, false, 0.0},
    {"CSAIL.g2o", 2, 1045, 1172, false, 0.0},
    {"MIT.g2o", 2, 808, 827, true, 4.41418e9},
    {"city10000.g2o", 2, 10000, 20687, true, 6.54163e8},
    {"kitti_00.g2o", 2, -1, 4677, false, 0.0},
    {"kitti_05.g2o", 2, -1, 2826, false, 0.0},
    {"sphere2500.g2o", 3, 2500, 4949, true, 2.54781e6},
    {"torus3D.g2o", 3, 5000, 9048, true, 2.94683e6},
    {"parking-garage.g2o", 3, 1661, 6275, true, 16720},
    {"smallGrid3D.g2o", 3, 125, 297, true, 115958},
    {"tinyGrid3D.g2o", 3, 9, 11, true, 213.064},
    {"sphere_bignoise_vertex3.g2o", 3, 2200, 8647, true, 1.76631e8},
    {"INTEL_carlone.g2o", 2, 1228, 1483, true, 5.14972e6},
    {"M3500.g2o", 2, 3500, 5453, true, 2.56667e6},
    {"M3500a.g2o", 2, 3500, 5453, true, 5.8265e7},
    {"M3500b.g2o", 2, 3500, 5453, true, 4.13299e7},
    {"FR079_P_toro.graph", 2, 989, 1217, true, 0.0},
    {"CSAIL_P_toro.graph", 2, 1045, 1172, true, 0.0},
};

std::filesystem::path posegraphDir() { return testing::dataPath("posegraph"); }

#define SKIP_WITHOUT_DATA()                                             \
  if (!std::filesystem::is_directory(posegraphDir())) {                 \
    GTEST_SKIP() << "no dataset folder at " << posegraphDir().string(); \
  }

class GraphDataset : public ::testing::TestWithParam<DatasetInfo> {};

TEST_P(GraphDataset, LoadsWithManifestCountsAndReferenceChi2) {
  SKIP_WITHOUT_DATA();
  const DatasetInfo& d = GetParam();
  const auto t0 = std::chrono::steady_clock::now();
  auto g = readGraphFile(posegraphDir() / d.file);
  const double load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(g.ok()) << g.error();
  EXPECT_EQ(g->dimension, d.dimension);
  EXPECT_EQ(g->edges.size(), static_cast<std::size_t>(d.edges));
  const auto ids = g->vertexIds();
  if (d.vertices >= 0) {
    EXPECT_EQ(ids.size(), static_cast<std::size_t>(d.vertices));
  }
  EXPECT_EQ(g->initial.size(), d.has_guess ? ids.size() : 0u);
  EXPECT_TRUE(g->repaired_edges.empty());
  EXPECT_EQ(g->skipped_lines, 0u);
  RecordProperty("vertices", static_cast<int>(ids.size()));
  RecordProperty("load_seconds", std::to_string(load_s));

  // Every information matrix is accepted by the noise model, and the factors' chi2 agrees
  // with PoseGraph::chi2 (e^T Omega e on the raw error).
  auto factors = g->toFactors();
  ASSERT_TRUE(factors.ok()) << factors.error();
  if (!d.has_guess) {
    return;
  }
  const double chi2 = g->chi2(g->initial);
  double factor_sum = 0.0;
  for (const auto& f : *factors) {
    factor_sum += f->chi2(g->initial);
  }
  EXPECT_NEAR(factor_sum, chi2, 1e-9 * chi2);
  std::printf("[ chi2     ] %-28s initial chi2 %.6g (reference %.6g)\n", d.file, chi2,
              d.initial_chi2);
  RecordProperty("initial_chi2", std::to_string(chi2));
  if (d.initial_chi2 > 0.0) {
    EXPECT_NEAR(chi2, d.initial_chi2, 1e-4 * d.initial_chi2) << d.file;
  }
}

// The initialisers on real graphs: complete, finite, and the chordal relaxation no worse than
// the spanning tree (on these files it is better by one to eight orders of magnitude).
TEST_P(GraphDataset, Initialisations) {
  SKIP_WITHOUT_DATA();
  const DatasetInfo& d = GetParam();
  auto g = readGraphFile(posegraphDir() / d.file);
  ASSERT_TRUE(g.ok()) << g.error();
  auto tree = core::initializeSpanningTree(*g, true);
  ASSERT_TRUE(tree.ok()) << tree.error();
  const auto t0 = std::chrono::steady_clock::now();
  auto chordal = core::initializeChordal(*g);
  const double chordal_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(chordal.ok()) << chordal.error();
  const std::size_t n = g->vertexIds().size();
  ASSERT_EQ(tree->size(), n);
  ASSERT_EQ(chordal->size(), n);
  const double chi2_tree = g->chi2(*tree);
  const double chi2_chordal = g->chi2(*chordal);
  ASSERT_TRUE(std::isfinite(chi2_tree));
  ASSERT_TRUE(std::isfinite(chi2_chordal));
  std::printf("[ init     ] %-28s tree chi2 %.6g, chordal chi2 %.6g (%.3f s)\n", d.file, chi2_tree,
              chi2_chordal, chordal_s);
  RecordProperty("chi2_tree", std::to_string(chi2_tree));
  RecordProperty("chi2_chordal", std::to_string(chi2_chordal));
  RecordProperty("chordal_seconds", std::to_string(chordal_s));
  EXPECT_LE(chi2_chordal, chi2_tree) << d.file;
}

INSTANTIATE_TEST_SUITE_P(PoseGraphs, GraphDataset, ::testing::ValuesIn(kDatasets),
                         [](const ::testing::TestParamInfo<DatasetInfo>& info) {
                           std::string name = info.param.file;
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

// Every *.g2o / *.graph in the folder is in the table above (so none is silently untested).
TEST(GraphDatasetFolder, EveryFileIsCovered) {
  SKIP_WITHOUT_DATA();
  std::map<std::string, bool> known;
  for (const DatasetInfo& d : kDatasets) {
    known[d.file] = true;
  }
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(posegraphDir())) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".g2o" && ext != ".graph") {
      continue;
    }
    ++files;
    EXPECT_TRUE(known.count(entry.path().filename().string()))
        << entry.path().filename().string() << " is not in the dataset table";
  }
  EXPECT_EQ(files, static_cast<int>(known.size()));
}

// The same CSAIL graph in g2o and TORO form: same topology, measurements and theta
// information, which only holds when TORO's I11 I12 I22 I33 I13 I23 order is honoured.
TEST(GraphDatasetFolder, ToroAndG2oCsailAgree) {
  SKIP_WITHOUT_DATA();
  auto g2o = readGraphFile(posegraphDir() / "CSAIL.g2o");
  auto toro = readGraphFile(posegraphDir() / "CSAIL_P_toro.graph");
  ASSERT_TRUE(g2o.ok()) << g2o.error();
  ASSERT_TRUE(toro.ok()) << toro.error();
  ASSERT_EQ(g2o->edges.size(), toro->edges.size());
  for (std::size_t i = 0; i < g2o->edges.size(); ++i) {
    const auto& a = g2o->edges[i];
    const auto& b = toro->edges[i];
    ASSERT_EQ(a.from, b.from);
    ASSERT_EQ(a.to, b.to);
    EXPECT_TRUE(a.z2.isApprox(b.z2, 1e-12)) << i;
    EXPECT_EQ(a.information(2, 2), b.information(2, 2)) << i;
  }
}

}  // namespace
}  // namespace omnimapper::io
