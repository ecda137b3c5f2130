// Unit tests of io::readGraphFile / parseGraph / writeG2o: bit-exact round trips, one clear
// message per kind of malformed input, TORO's information order, format detection and the
// information-matrix policies. Fixtures are generated here (fixed seeds) or written inline.
#include "omnimapper/io/graph_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "omnimapper/core/graph/noise_model.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::io {
namespace {

using core::PoseGraph;
using core::PoseGraphEdge;
using core::X;
using omnimapper::testing::errorOf;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::uint64_t bits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

::testing::AssertionResult bitEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ";
  }
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (bits(a.data()[i]) != bits(b.data()[i])) {
      return ::testing::AssertionFailure()
             << "entry " << i << " differs: " << a.data()[i] << " vs " << b.data()[i];
    }
  }
  return ::testing::AssertionSuccess();
}

Eigen::MatrixXd randomSpd(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    a.data()[i] = u(rng);
  }
  Eigen::MatrixXd m = a * a.transpose() + 0.5 * Eigen::MatrixXd::Identity(n, n);
  return 100.0 / 3.0 * m;  // full-precision entries
}

Eigen::Quaterniond randomQuaternion(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

PoseGraph randomGraph(int dimension, int vertices, int edges, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_int_distribution<int> pick(0, vertices - 1);
  PoseGraph g;
  g.dimension = dimension;
  for (int v = 0; v < vertices; ++v) {
    if (dimension == 2) {
      g.initial.insertPose2(X(v), core::Pose2(u(rng), u(rng), angle(rng)));
    } else {
      g.initial.insertPose3(
          X(v), core::Pose3(randomQuaternion(rng), Eigen::Vector3d(u(rng), u(rng), u(rng))));
    }
  }
  for (int k = 0; k < edges; ++k) {
    PoseGraphEdge e;
    e.from = static_cast<std::uint64_t>(k < vertices - 1 ? k : pick(rng));
    e.to = k < vertices - 1 ? e.from + 1 : static_cast<std::uint64_t>(pick(rng));
    if (e.to == e.from) {
      e.to = (e.from + 1) % static_cast<std::uint64_t>(vertices);
    }
    if (dimension == 2) {
      e.z2 = core::Pose2(u(rng), u(rng), angle(rng));
      e.information = randomSpd(3, rng);
    } else {
      e.z3 = core::Pose3(randomQuaternion(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)));
      e.information = randomSpd(6, rng);
    }
    g.edges.push_back(e);
  }
  g.fixed = {0, 3};
  return g;
}

// Everything a round trip must reproduce; `quaternion_ulps` relaxes only the rotation part.
void expectSameGraph(const PoseGraph& a, const PoseGraph& b, double quaternion_tol = 0.0) {
  ASSERT_EQ(a.dimension, b.dimension);
  EXPECT_EQ(a.fixed, b.fixed);
  ASSERT_EQ(a.edges.size(), b.edges.size());
  ASSERT_EQ(a.initial.size(), b.initial.size());
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    const PoseGraphEdge& ea = a.edges[i];
    const PoseGraphEdge& eb = b.edges[i];
    EXPECT_EQ(ea.from, eb.from);
    EXPECT_EQ(ea.to, eb.to);
    EXPECT_TRUE(bitEqual(ea.information, eb.information)) << "edge " << i;
    if (a.dimension == 2) {
      EXPECT_TRUE(bitEqual(Eigen::Vector3d(ea.z2.x(), ea.z2.y(), ea.z2.theta()),
                           Eigen::Vector3d(eb.z2.x(), eb.z2.y(), eb.z2.theta())))
          << "edge " << i;
    } else {
      EXPECT_TRUE(bitEqual(ea.z3.translation(), eb.z3.translation())) << "edge " << i;
      if (quaternion_tol == 0.0) {
        EXPECT_TRUE(bitEqual(ea.z3.rotation().coeffs(), eb.z3.rotation().coeffs())) << "edge " << i;
      } else {
        EXPECT_LE((ea.z3.rotation().coeffs() - eb.z3.rotation().coeffs()).cwiseAbs().maxCoeff(),
                  quaternion_tol);
      }
    }
  }
  for (const auto& [key, va] : a.initial) {
    const core::Variable* vb = b.initial.find(key);
    ASSERT_NE(vb, nullptr) << key.toString();
    ASSERT_EQ(va.type(), vb->type());
    if (quaternion_tol == 0.0 || a.dimension == 2) {
      EXPECT_TRUE(bitEqual(va.value(), vb->value())) << key.toString();
    } else {
      EXPECT_TRUE(bitEqual(va.value().head<3>(), vb->value().head<3>())) << key.toString();
      EXPECT_LE((va.value().tail<4>() - vb->value().tail<4>()).cwiseAbs().maxCoeff(),
                quaternion_tol);
    }
  }
}

std::filesystem::path writeText(const std::filesystem::path& dir, const std::string& name,
                                const std::string& text) {
  auto path = dir / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

GraphReadOptions readAs(GraphFormat format,
                        InformationPolicy policy = InformationPolicy::kReject) {
  GraphReadOptions o;
  o.format = format;
  o.information_policy = policy;
  return o;
}

core::PoseGraph parseOk(const std::string& text, const GraphReadOptions& o = GraphReadOptions()) {
  auto r = parseGraph(text, "test.g2o", o);
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() ? *r : core::PoseGraph();
}

// ---- round trips ----------------------------------------------------------------------------

// writeG2o(file, g), then readGraphFile(file); both must succeed (else a test
// failure and an empty graph).
PoseGraph writeAndRead(const PoseGraph& g, const std::filesystem::path& file) {
  const core::Status written = writeG2o(file, g);
  EXPECT_TRUE(written.ok()) << written.message();
  auto r = readGraphFile(file);
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() ? *r : PoseGraph();
}

TEST(GraphFileRoundTrip, TwoDimensionalIsBitExact) {
  std::mt19937_64 rng(7);
  const PoseGraph g = randomGraph(2, 60, 150, rng);
  const PoseGraph r = writeAndRead(g, testing::scratchDir("graph_file_rt2") / "g.g2o");
  ASSERT_FALSE(HasFailure());
  expectSameGraph(g, r);
  EXPECT_EQ(formatG2o(g), formatG2o(r));
}

// .g2o.gz and .g2o.bz2 read through io::LineSource: the same graph as the plain file,
// and the errors still name the compressed file and the line.
TEST(GraphFileRoundTrip, GzipAndBzip2FilesReadLikePlainOnes) {
  std::mt19937_64 rng(17);
  const PoseGraph g = randomGraph(2, 40, 90, rng);
  const auto dir = testing::scratchDir("graph_file_compressed");
  const std::string text = formatG2o(g);
  omnimapper::testing::writeGzip(dir / "g.g2o.gz", text);
  omnimapper::testing::writeBzip2(dir / "g.g2o.bz2", text);
  for (const char* name : {"g.g2o.gz", "g.g2o.bz2"}) {
    auto r = readGraphFile(dir / name);
    ASSERT_TRUE(r.ok()) << name << ": " << r.error();
    expectSameGraph(g, *r);
    EXPECT_EQ(formatG2o(*r), text) << name;
  }
  omnimapper::testing::writeBzip2(dir / "bad.g2o.bz2", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 x 0 0\n");
  EXPECT_THAT(errorOf(readGraphFile(dir / "bad.g2o.bz2")),
              StartsWith((dir / "bad.g2o.bz2").string() + ":2: "));
}

// Pose3 normalises its quaternion on construction, and re-normalising an already normalised
// quaternion can move it by an ulp; the reader stores a quaternion that its own normalisation
// reproduces exactly. So an in-memory graph round-trips to within 2 ulps on the quaternions
// (translations and information exactly), and everything read from a file round-trips
// bit-exactly from then on.
TEST(GraphFileRoundTrip, ThreeDimensionalIsBitExact) {
  std::mt19937_64 rng(11);
  const PoseGraph g = randomGraph(3, 300, 700, rng);
  const auto dir = testing::scratchDir("graph_file_rt3");
  const PoseGraph first = writeAndRead(g, dir / "a.g2o");
  ASSERT_FALSE(HasFailure());
  expectSameGraph(g, first, 4.5e-16);
  const PoseGraph second = writeAndRead(first, dir / "b.g2o");
  ASSERT_FALSE(HasFailure());
  expectSameGraph(first, second);
  EXPECT_EQ(formatG2o(first), formatG2o(second));
}

// Many quaternions typed with few digits (as in the public files), read, written and read.
TEST(GraphFileRoundTrip, FileQuaternionsReproduceExactly) {
  std::mt19937_64 rng(3);
  std::string text;
  char buf[256];
  for (int v = 0; v < 20000; ++v) {
    const Eigen::Quaterniond q = randomQuaternion(rng);
    std::snprintf(buf, sizeof buf, "VERTEX_SE3:QUAT %d 1 2 3 %.7f %.7f %.7f %.7f\n", v, q.x(),
                  q.y(), q.z(), q.w());
    text += buf;
  }
  const PoseGraph a = parseOk(text);
  const PoseGraph b = parseOk(formatG2o(a));
  expectSameGraph(a, b);
  for (const auto& [key, v] : a.initial) {
    ASSERT_NEAR(v.value().tail<4>().norm(), 1.0, 1e-15) << key.toString();
  }
}

TEST(GraphFileRoundTrip, EdgesOnlyAndFix) {
  std::mt19937_64 rng(5);
  PoseGraph g = randomGraph(2, 20, 40, rng);
  g.initial = core::Values();
  g.fixed = {2};
  const PoseGraph r = parseOk(formatG2o(g));
  EXPECT_TRUE(r.initial.empty());
  expectSameGraph(g, r);
  EXPECT_EQ(r.vertexIds().size(), 20u);
}

TEST(GraphFileRoundTrip, WritesExplicitValuesAndSkipsNonPoseVariables) {
  std::mt19937_64 rng(9);
  const PoseGraph g = randomGraph(2, 5, 6, rng);
  core::Values values;
  values.insertPose2(X(0), core::Pose2(1.0 / 3.0, 2.0, 0.5));
  values.insert(core::L(0), core::Variable::fromPoint2(Eigen::Vector2d(1, 2)));
  const std::string text = formatG2o(g, &values);
  EXPECT_EQ(text.find("L0"), std::string::npos);
  // One vertex written for edges among six: reading it back is an error now
  // (an edge to an undeclared vertex, issue 14); the vertex line is exact.
  EXPECT_FALSE(parseGraph(text, "test.g2o").ok());
  const std::string vertex = text.substr(0, text.find('\n') + 1);
  const PoseGraph r = parseOk(vertex);
  ASSERT_EQ(r.initial.size(), 1u);
  EXPECT_EQ(bits(r.initial.pose2(X(0)).x()), bits(1.0 / 3.0));
}

TEST(GraphFileWrite, RejectsMismatchedGraphAndNamesPath) {
  PoseGraph g;
  g.dimension = 2;
  PoseGraphEdge e;
  e.from = 0;
  e.to = 1;
  e.information = Eigen::MatrixXd::Identity(6, 6);
  g.edges.push_back(e);
  const auto dir = testing::scratchDir("graph_file_write_bad");
  const core::Status s = writeG2o(dir / "bad.g2o", g);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("bad.g2o"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("6x6"), std::string::npos) << s.message();
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.g2o"));

  g.edges[0].information = Eigen::MatrixXd::Identity(3, 3);
  g.initial.insertPose3(X(0), core::Pose3());
  const core::Status s2 = writeG2o(dir / "bad.g2o", g);
  ASSERT_FALSE(s2.ok());
  EXPECT_NE(s2.message().find("Pose3"), std::string::npos) << s2.message();
}

TEST(GraphFileWrite, MissingFolderNamesPath) {
  std::mt19937_64 rng(1);
  const PoseGraph g = randomGraph(2, 3, 2, rng);
  const auto path = testing::scratchDir("graph_file_nodir") / "no" / "such" / "g.g2o";
  const core::Status s = writeG2o(path, g);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path.string()), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("No such file"), std::string::npos) << s.message();
}

// ---- malformed input: one message per kind, with file:line ----------------------------------

struct BadCase {
  const char* kind;
  const char* text;
  int line;
  const char* expect;  // a phrase specific to this kind
};

const BadCase kBadCases[] = {
    {"field count", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0\n", 2,
     "EDGE_SE2 expects 11 numbers after the tag (id1 id2 dx dy dtheta I11 I12 I13 I22 I23 I33), "
     "found 10"},
    {"3D field count", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0\n", 1,
     "VERTEX_SE3:QUAT expects 8 numbers after the tag"},
    {"non-numeric", "VERTEX_SE2 0 0 abc 0\n", 1, "field 'y': expected a number, found 'abc'"},
    {"trailing junk", "VERTEX_SE2 0 0 1.5x 0\n", 1, "field 'y': expected a number, found '1.5x'"},
    {"NaN", "# header\nVERTEX_SE2 0 0 0 nan\n", 2, "field 'theta' is not finite ('nan')"},
    {"Inf", "EDGE_SE2 0 1 1 0 0 inf 0 0 1 0 1\n", 1, "field 'I11' is not finite ('inf')"},
    {"overflow", "EDGE_SE2 0 1 1e400 0 0 1 0 0 1 0 1\n", 1, "field 'dx' is not finite ('1e400')"},
    {"3D info field", "EDGE_SE3:QUAT 0 1 0 0 0 0 0 0 1 1 0 0 0 0 0 1 0 0 0 0 1 x 0 0 1 0 0 1 0 1\n",
     1, "field 'I34': expected a number, found 'x'"},
    {"non-PD information", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 2 0 1 0 1\n", 2,
     "EDGE_SE2 0 -> 1: information matrix is not positive definite (smallest eigenvalue -1"},
    {"mixed 2D/3D", "VERTEX_SE2 0 0 0 0\n\nVERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n", 3,
     "VERTEX_SE3:QUAT is a 3D record, but the graph is 2D (line 1, VERTEX_SE2); 2D and 3D "
     "records cannot be mixed"},
    {"duplicate vertex", "VERTEX_SE2 3 0 0 0\nVERTEX_SE2 4 0 0 0\nVERTEX_SE2 3 1 0 0\n", 3,
     "vertex 3 is defined twice (first at line 1)"},
    {"zero quaternion vertex", "VERTEX_SE3:QUAT 0 1 2 3 0 0 0 0\n", 1,
     "VERTEX_SE3:QUAT quaternion (qx qy qz qw) has zero norm"},
    {"zero quaternion edge",
     "EDGE_SE3:QUAT 0 1 0 0 0 0 0 0 0 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n", 1,
     "EDGE_SE3:QUAT quaternion (qx qy qz qw) has zero norm"},
    {"self-loop", "EDGE_SE2 4 4 1 0 0 1 0 0 1 0 1\n", 1,
     "EDGE_SE2 connects vertex 4 to itself (self-loop)"},
    {"unknown tag", "VERTEX_SE2 0 0 0 0\nVERTEX_XY 1 2 3\n", 2,
     "unknown record tag 'VERTEX_XY'; a g2o pose graph has"},
    {"unknown TORO tag", "VERTEX2 0 0 0 0\nFOO 1\n", 2,
     "unknown record tag 'FOO'; a TORO 2D pose graph has"},
    {"TORO EQUIV", "VERTEX2 0 0 0 0\nVERTEX2 1 0 0 0\nEQUIV 0 1\n", 3,
     "TORO EQUIV (vertex equivalence) is not supported"},
    {"TORO 3D", "VERTEX3 0 0 0 0 0 0 0\n", 1, "TORO 3D record 'VERTEX3' is not supported"},
    {"negative id", "VERTEX_SE2 -1 0 0 0\n", 1,
     "field 'id': expected a vertex id (an integer from 0 to 2^56-1), found '-1'"},
    {"fractional id", "EDGE_SE2 0 1.5 1 0 0 1 0 0 1 0 1\n", 1,
     "field 'id2': expected a vertex id (an integer from 0 to 2^56-1), found '1.5'"},
    {"FIX of unknown vertex", "VERTEX_SE2 0 0 0 0\nFIX 9\n", 2,
     "FIX names vertex 9, which no vertex or edge record mentions"},
    {"FIX without id", "VERTEX_SE2 0 0 0 0\nFIX\n", 2, "FIX expects one or more vertex ids"},
    {"mixed formats", "VERTEX_SE2 0 0 0 0\nEDGE2 0 1 1 0 0 1 0 1 1 0 0\n", 2,
     "'EDGE2' is a TORO record, but the file is read as g2o (detected from line 1, VERTEX_SE2)"},
    {"undetectable", "# comment\n\nHELLO 1 2\n", 3,
     "cannot detect the file format from the first record tag 'HELLO'"},
};

TEST(GraphFileErrors, EachKindHasItsOwnMessageWithFileAndLine) {
  std::vector<std::string> messages;
  for (const BadCase& c : kBadCases) {
    SCOPED_TRACE(c.kind);
    auto r = parseGraph(c.text, "bad.g2o");
    ASSERT_FALSE(r.ok());
    const std::string where = "bad.g2o:" + std::to_string(c.line) + ": ";
    EXPECT_EQ(r.error().rfind(where, 0), 0u) << r.error();
    EXPECT_NE(r.error().find(c.expect), std::string::npos) << r.error();
    messages.push_back(r.error());
  }
  for (std::size_t i = 0; i < messages.size(); ++i) {
    for (std::size_t j = i + 1; j < messages.size(); ++j) {
      EXPECT_NE(messages[i], messages[j]);
    }
  }
}

TEST(GraphFileErrors, FileErrorsNameThePath) {
  const auto dir = testing::scratchDir("graph_file_errors");
  const auto path = writeText(dir, "broken.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 x 0 0\n");
  EXPECT_THAT(errorOf(readGraphFile(path)), StartsWith(path.string() + ":2: "));
  EXPECT_THAT(errorOf(readGraphFile(dir / "missing.g2o")),
              AllOf(HasSubstr("cannot open '" + (dir / "missing.g2o").string() + "'"),
                    HasSubstr("No such file or directory")));
  EXPECT_THAT(errorOf(readGraphFile(dir)), HasSubstr("is a directory"));
}

TEST(GraphFileErrors, EmptyFileIsAnError) {
  for (const char* text : {"", "\n\n", "# only a comment\n", "FIX 0\n"}) {
    EXPECT_THAT(errorOf(parseGraph(text, "empty.g2o")),
                HasSubstr("empty.g2o: no vertex or edge records"))
        << text;
  }
}

// ---- parsing details ------------------------------------------------------------------------

TEST(GraphFileParse, ToroInformationOrder) {
  // Information [11 12 13; 12 22 23; 13 23 33] in TORO order I11 I12 I22 I33 I13 I23 and in
  // g2o order I11 I12 I13 I22 I23 I33 must give the same matrix.
  const PoseGraph toro =
      parseOk("VERTEX2 0 0 0 0\nVERTEX2 1 1 2 0.5\nEDGE2 0 1 1 2 0.5 11 12 22 33 13 23\n");
  const PoseGraph g2o = parseOk("EDGE_SE2 0 1 1 2 0.5 11 12 13 22 23 33\n");
  Eigen::Matrix3d expected;
  expected << 11, 12, 13, 12, 22, 23, 13, 23, 33;
  ASSERT_EQ(toro.edges.size(), 1u);
  EXPECT_EQ(toro.edges[0].information, Eigen::MatrixXd(expected));
  EXPECT_EQ(g2o.edges[0].information, Eigen::MatrixXd(expected));
  EXPECT_EQ(toro.dimension, 2);
  EXPECT_TRUE(toro.initial.pose2(X(1)).isApprox(core::Pose2(1, 2, 0.5), 0.0));
  EXPECT_TRUE(toro.edges[0].z2.isApprox(core::Pose2(1, 2, 0.5), 0.0));
}

TEST(GraphFileParse, ThreeDimensionalInformationLayout) {
  // Upper triangle, row-major, in (x y z qx qy qz) order: value k goes to the k-th slot.
  std::string line = "EDGE_SE3:QUAT 5 7 1 2 3 0 0 0 1";
  Eigen::Matrix<double, 6, 6> expected = Eigen::Matrix<double, 6, 6>::Zero();
  int k = 0;
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) {
      const double v = r == c ? 100.0 + r : 0.01 * (++k);
      expected(r, c) = expected(c, r) = v;
      line += " " + std::to_string(v);
    }
  }
  const PoseGraph g = parseOk(line + "\n");
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.dimension, 3);
  EXPECT_TRUE(g.edges[0].information.isApprox(expected, 1e-15));
  EXPECT_EQ(g.edges[0].from, 5u);
  EXPECT_EQ(g.edges[0].to, 7u);
}

TEST(GraphFileParse, QuaternionsAreNormalised) {
  // Within io::kQuaternionNormTolerance a quaternion is renormalised; beyond
  // it (norm 2) it is an error, as for trajectory files (issue 14).
  const PoseGraph g = parseOk(
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1.005\nVERTEX_SE3:QUAT 1 0 0 0 0.501 0.5 0.5 0.5\n"
      "EDGE_SE3:QUAT 0 1 0 0 0 0 0 0 0.996 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n");
  const core::Pose3 p0 = g.initial.pose3(X(0));
  EXPECT_NEAR(p0.rotation().w(), 1.0, 1e-16);
  EXPECT_NEAR(g.edges[0].z3.rotation().w(), 1.0, 1e-16);
  EXPECT_NEAR(g.initial.at(X(1)).value().tail<4>().norm(), 1.0, 1e-16);
  EXPECT_FALSE(parseGraph("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 2\n", "test.g2o").ok());
}

TEST(GraphFileParse, DetectionCommentsBlankLinesAndCrLf) {
  const PoseGraph g = parseOk(
      "# a comment\n\n   \n  # indented comment\r\n"
      "VERTEX_SE2 0 0 0 0\r\nVERTEX_SE2\t1  1 0 0\r\n"
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\r\n");
  EXPECT_EQ(g.initial.size(), 2u);
  EXPECT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.skipped_lines, 0u);

  const PoseGraph toro = parseOk("\n# TORO\nEDGE2 0 1 1 0 0 1 0 1 1 0 0\n");
  EXPECT_EQ(toro.edges.size(), 1u);
  EXPECT_TRUE(toro.initial.empty());
}

TEST(GraphFileParse, ForcedFormat) {
  const GraphReadOptions toro = readAs(GraphFormat::kToro);
  EXPECT_THAT(errorOf(parseGraph("VERTEX_SE2 0 0 0 0\n", "forced.graph", toro)),
              HasSubstr("forced.graph:1: 'VERTEX_SE2' is a g2o record, but the file is read "
                        "as TORO (as requested by the caller)"));
  EXPECT_TRUE(parseGraph("VERTEX_SE2 0 0 0 0\n", "forced.g2o", readAs(GraphFormat::kG2o)).ok());
  EXPECT_TRUE(parseGraph("VERTEX2 0 0 0 0\n", "forced.graph", toro).ok());
}

TEST(GraphFileParse, AllowListedTagsAreSkippedAndCounted) {
  const PoseGraph g = parseOk(
      "VERTEX_SE2 0 0 0 0\nROBOTLASER1 0 -1.57 3.14 0.01 30 0.1 0 0 3 1 2 3 0 0 0 0 0 0 0 0 0 "
      "0 0 0 0 0 0 host 0\nVERTEX_SE2 1 1 0 0\nROBOTLASER1 junk\n");
  EXPECT_EQ(g.initial.size(), 2u);
  EXPECT_EQ(g.skipped_lines, 2u);
}

TEST(GraphFileParse, FixWithSeveralIdsAndEdgeOnlyVertices) {
  const PoseGraph g = parseOk(
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n"
      "FIX 0 2\n");
  EXPECT_EQ(g.fixed, (std::set<std::uint64_t>{0, 2}));
  EXPECT_EQ(g.vertexIds(), (std::vector<std::uint64_t>{0, 1, 2}));
}

TEST(GraphFileParse, PlusSignAndExponents) {
  const PoseGraph g = parseOk("VERTEX_SE2 0 +1.5 -2e-3 1E+0\n");
  const core::Pose2 p = g.initial.pose2(X(0));
  EXPECT_EQ(p.x(), 1.5);
  EXPECT_EQ(p.y(), -2e-3);
  EXPECT_EQ(p.theta(), 1.0);
}

// ---- information policy ---------------------------------------------------------------------

TEST(GraphFileInformation, RepairClampsEigenvaluesAndRecordsTheEdge) {
  // Edge 1 has eigenvalues {3, -1, 1}: indefinite.
  const std::string text =
      "EDGE_SE2 0 1 1 0 0 4 0 0 4 0 4\nEDGE_SE2 1 2 1 0 0 1 2 0 1 0 1\n"
      "EDGE_SE2 2 3 1 0 0 9 0 0 9 0 9\n";
  auto rejected = parseGraph(text, "np.g2o");
  ASSERT_FALSE(rejected.ok());
  EXPECT_EQ(rejected.error().rfind("np.g2o:2: ", 0), 0u) << rejected.error();
  EXPECT_NE(rejected.error().find("InformationPolicy::kRepair"), std::string::npos);

  const PoseGraph g = parseOk(text, readAs(GraphFormat::kAuto, InformationPolicy::kRepair));
  ASSERT_EQ(g.repaired_edges, (std::vector<std::size_t>{1}));
  EXPECT_EQ(g.edges[0].information, Eigen::MatrixXd(4.0 * Eigen::Matrix3d::Identity()));
  const Eigen::MatrixXd& m = g.edges[1].information;
  EXPECT_EQ(m, m.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  EXPECT_NEAR(es.eigenvalues()[0], 3e-9, 1e-15);
  EXPECT_NEAR(es.eigenvalues()[1], 1.0, 1e-12);
  EXPECT_NEAR(es.eigenvalues()[2], 3.0, 1e-12);
  EXPECT_TRUE(core::NoiseModel::fromInformation(m).ok());
  // The positive part is kept: the eigenvector of 3 is (1, 1, 0) / sqrt(2).
  EXPECT_NEAR((m * Eigen::Vector3d(1, 1, 0)).x(), 3.0, 1e-12);
}

TEST(GraphFileInformation, NothingToRepair) {
  const GraphReadOptions repair = readAs(GraphFormat::kAuto, InformationPolicy::kRepair);
  EXPECT_THAT(errorOf(parseGraph("EDGE_SE2 0 1 1 0 0 -1 0 0 -1 0 -1\n", "neg.g2o", repair)),
              HasSubstr("neg.g2o:1: EDGE_SE2 0 -> 1: information matrix has no positive "
                        "eigenvalue"));
  EXPECT_THAT(errorOf(parseGraph("EDGE_SE2 0 1 1 0 0 0 0 0 0 0 0\n", "zero.g2o")),
              HasSubstr("not positive definite"));
}

TEST(GraphFileInformation, SingularIsNotPositiveDefinite) {
  // Rank 2: [1 1 0; 1 1 0; 0 0 1].
  EXPECT_THAT(errorOf(parseGraph("EDGE_SE2 0 1 1 0 0 1 1 0 1 0 1\n", "sing.g2o")),
              HasSubstr("not positive definite"));
}

}  // namespace
}  // namespace omnimapper::io
