#include "omnimapper/io/graph_file.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <system_error>
#include <vector>

#include "field_views.h"
#include "omnimapper/core/base/check.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/line_source.h"
#include "omnimapper/io/trajectory_file.h"

// Reader policies (the contract beyond graph_file.h, stated once here):
//  * Blank lines and lines whose first non-blank character is '#' are ignored; '\r' before
//    '\n' is tolerated.
//  * Every other line is a record whose first token is its tag. The format (g2o or TORO) is
//    the one of the first record unless GraphReadOptions::format forces it; a record of the
//    other format later is an error.
//  * Unknown tags are an error naming the tag and line, with one exception: an allow-list of
//    tags that carry no pose-graph information (g2o's ROBOTLASER1 sensor-data record) is
//    skipped and counted in PoseGraph::skipped_lines. TORO's EQUIV is NOT skipped: it merges
//    two vertices, so ignoring it would silently drop a constraint; it is reported as
//    unsupported. TORO 3D (VERTEX3/EDGE3) is reported as unsupported.
//  * Each malformed record fails with "<file>:<line>: <what was expected>": wrong number of
//    fields, a token that is not a number, NaN/Inf, a vertex id that is not an integer in
//    [0, 2^56), a 2D record in a 3D graph (or the reverse), a vertex defined twice, an edge
//    from a vertex to itself, a quaternion of (near) zero norm, a FIX of a vertex no record
//    mentions, an information matrix that is not positive definite (kReject) or that has no
//    positive eigenvalue at all (kRepair cannot help).
//  * Positive definite means: smallest eigenvalue > n * eps * largest (numerical rank). kRepair
//    replaces V diag(l) V^T by V diag(max(l, kRepairRelativeFloor * l_max)) V^T.
//  * FIX takes one or more ids (g2o's loader reads ids until the end of the line).

namespace omnimapper::io {

namespace {

using core::Key;
using core::PoseGraph;
using core::PoseGraphEdge;
using core::Result;
using core::Status;

// Positive definite means positive to numerical rank: an eigenvalue below n * eps * lambda_max
// is within the eigen-solver's own rounding error of zero (Golub & Van Loan, Matrix
// Computations, 4th ed., Sec. 8.1.2 and 5.4.1), so the matrix cannot be told apart from a
// singular or indefinite one. Deliberately not stricter: real files are badly conditioned
// (INTEL_carlone.g2o has an edge with lambda_min / lambda_max = 4e-12) yet valid.
constexpr double kPdRelativeTolerance = std::numeric_limits<double>::epsilon();
// Repaired eigenvalues are raised to this fraction of the largest one: small enough not to
// add information that was not there, large enough to keep the condition number at 1e9.
constexpr double kRepairRelativeFloor = 1e-9;
// A quaternion shorter than this cannot be normalised into a meaningful rotation.
constexpr double kMinQuaternionNorm = 1e-6;

enum class RecordKind { kVertex, kEdge, kFix };

struct RecordSpec {
  std::string_view tag;
  GraphFormat format;
  int dimension;  ///< 2 or 3; 0 for FIX, which carries no dimension
  RecordKind kind;
  int numbers;  ///< numbers after the tag; 0 for FIX (one or more ids)
  std::string_view layout;
};

constexpr RecordSpec kRecords[] = {
    {"VERTEX_SE2", GraphFormat::kG2o, 2, RecordKind::kVertex, 4, "id x y theta"},
    {"EDGE_SE2", GraphFormat::kG2o, 2, RecordKind::kEdge, 11,
     "id1 id2 dx dy dtheta I11 I12 I13 I22 I23 I33"},
    {"VERTEX_SE3:QUAT", GraphFormat::kG2o, 3, RecordKind::kVertex, 8, "id x y z qx qy qz qw"},
    {"EDGE_SE3:QUAT", GraphFormat::kG2o, 3, RecordKind::kEdge, 30,
     "id1 id2 x y z qx qy qz qw, then the 21 upper-triangular information values"},
    {"FIX", GraphFormat::kG2o, 0, RecordKind::kFix, 0, "one or more vertex ids"},
    {"VERTEX2", GraphFormat::kToro, 2, RecordKind::kVertex, 4, "id x y theta"},
    {"EDGE2", GraphFormat::kToro, 2, RecordKind::kEdge, 11,
     "id1 id2 dx dy dtheta I11 I12 I22 I33 I13 I23"},
};

// Tags that hold sensor data attached to a vertex, not pose-graph structure.
constexpr std::string_view kSkippedG2oTags[] = {"ROBOTLASER1"};

const RecordSpec* findRecord(std::string_view tag) {
  for (const RecordSpec& r : kRecords) {
    if (r.tag == tag) {
      return &r;
    }
  }
  return nullptr;
}

bool isSkippedTag(std::string_view tag) {
  return std::find(std::begin(kSkippedG2oTags), std::end(kSkippedG2oTags), tag) !=
         std::end(kSkippedG2oTags);
}

const char* formatName(GraphFormat f) { return f == GraphFormat::kToro ? "TORO" : "g2o"; }

// TORO's EDGE2 stores the information as I11 I12 I22 I33 I13 I23 (Grisetti et al.'s TORO
// file format), unlike g2o's row-major upper triangle I11 I12 I13 I22 I23 I33.
constexpr int kToroInfoRow[6] = {0, 0, 1, 2, 0, 1};
constexpr int kToroInfoCol[6] = {0, 1, 1, 2, 2, 2};

// The name of the k-th number after the tag, for messages.
std::string fieldName(const RecordSpec& spec, int k) {
  if (spec.kind == RecordKind::kFix) {
    return "vertex id";
  }
  if (spec.kind == RecordKind::kEdge && spec.dimension == 3 && k >= 9) {
    // Row-major upper triangle of the 6x6 information in (x y z qx qy qz) order.
    int idx = k - 9, r = 0;
    while (idx >= 6 - r) {
      idx -= 6 - r;
      ++r;
    }
    return "I" + std::to_string(r + 1) + std::to_string(r + idx + 1);
  }
  std::string_view layout = spec.layout;
  for (int i = 0; i < k; ++i) {
    layout.remove_prefix(layout.find(' ') + 1);
  }
  return std::string(layout.substr(0, layout.find(' ')));
}

enum class NumberError { kNone, kNotNumber, kNotFinite };

// Locale-independent and correctly rounded (std::from_chars), so that a number written with
// 17 significant digits reads back to the same double.
NumberError toDouble(std::string_view tok, double& out) {
  if (!tok.empty() && tok.front() == '+') {
    tok.remove_prefix(1);
  }
  if (tok.empty()) {
    return NumberError::kNotNumber;
  }
  const char* end = tok.data() + tok.size();
  auto [ptr, ec] = std::from_chars(tok.data(), end, out);
  if (ptr != end) {
    return NumberError::kNotNumber;
  }
  if (ec == std::errc::result_out_of_range) {
    // from_chars reports underflow and overflow alike: underflow to a denormal or zero is a
    // valid (tiny) number, overflow is an infinity.
    const std::string copy(tok);
    out = std::strtod(copy.c_str(), nullptr);
  } else if (ec != std::errc()) {
    return NumberError::kNotNumber;
  }
  return std::isfinite(out) ? NumberError::kNone : NumberError::kNotFinite;
}

// Normalising a unit quaternion again is not always a no-op in floating point: |q|^2 can
// round to a value whose square root is not exactly 1 (measured here: about a third of
// once-normalised random quaternions move by an ulp when normalised again, and repeating the
// normalisation can cycle). Pose3 normalises in its constructor, so a quaternion written with
// 17 digits and read back would drift by an ulp per round trip. Instead, after normalising,
// the largest component is nudged by single ulps (towards |q| = 1) until Pose3's own
// normalisation leaves q unchanged; this takes at most a few steps and moves q by at most
// ~2 ulps from q / |q|, and the result then reproduces itself exactly on every later read.
Eigen::Quaterniond stableNormalized(const Eigen::Quaterniond& in) {
  Eigen::Quaterniond q = in.normalized();
  for (int i = 0; i < 64; ++i) {
    if (core::Pose3(q, Eigen::Vector3d::Zero()).rotation().coeffs() == q.coeffs()) {
      break;
    }
    const double s = q.coeffs().squaredNorm();
    Eigen::Index k = 0;
    q.coeffs().cwiseAbs().maxCoeff(&k);
    double& c = q.coeffs()[k];
    const bool grow = s < 1.0;
    c = std::nextafter(c, grow == (c > 0.0) ? HUGE_VAL : -HUGE_VAL);
  }
  return q;
}

struct Spectrum {
  double min;
  double max;
};

template <int N>
Spectrum spectrum(const Eigen::Matrix<double, N, N>& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(m, Eigen::EigenvaluesOnly);
  return {es.eigenvalues().minCoeff(), es.eigenvalues().maxCoeff()};
}

template <int N>
Eigen::Matrix<double, N, N> clampEigenvalues(const Eigen::Matrix<double, N, N>& m, double floor) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(m);
  const Eigen::Matrix<double, N, 1> l = es.eigenvalues().cwiseMax(floor);
  const Eigen::Matrix<double, N, N>& v = es.eigenvectors();
  Eigen::Matrix<double, N, N> r = v * l.asDiagonal() * v.transpose();
  return 0.5 * (r + r.transpose());  // exactly symmetric, as the noise model checks
}

class Parser {
 public:
  Parser(std::string name, const GraphReadOptions& options)
      : name_(std::move(name)), options_(options) {}

  Result<PoseGraph> parse(LineSource& lines) {
    const Status read = lines.forEach("", [&](const std::string& text) {
      tokenize(text);
      if (tokens_.empty() || tokens_[0].front() == '#') return Status::Ok();
      return record(lines.lineNumber());
    });
    if (!read.ok()) return read;
    if (!has_records_) {
      return Status::Error(name_ + ": no vertex or edge records found (empty file?); expected " +
                           "g2o (VERTEX_SE2/EDGE_SE2/VERTEX_SE3:QUAT/EDGE_SE3:QUAT) or TORO " +
                           "(VERTEX2/EDGE2) records");
    }
    for (const auto& [id, fix_line] : fix_lines_) {
      if (vertex_lines_.count(id) == 0 && edge_vertices_.count(id) == 0) {
        return error(fix_line, "FIX names vertex " + std::to_string(id) +
                                   ", which no vertex or edge record mentions");
      }
    }
    if (Status s = checkDeclared(); !s.ok()) return s;
    graph_.dimension = dimension_ == 0 ? 2 : dimension_;
    return std::move(graph_);
  }

 private:
  // A file that declares vertices must declare all of them: otherwise a typo
  // in an edge id silently adds a vertex that only that edge constrains.
  // Edges-only files (no VERTEX record) are a supported form of their own.
  Status checkDeclared() const {
    if (vertex_lines_.empty()) return Status::Ok();
    const std::pair<const std::uint64_t, std::size_t>* first = nullptr;
    for (const auto& entry : edge_vertices_) {
      if (vertex_lines_.count(entry.first) == 0 &&
          (first == nullptr || entry.second < first->second)) {
        first = &entry;
      }
    }
    if (first == nullptr) return Status::Ok();
    return error(first->second, "an edge names vertex " + std::to_string(first->first) +
                                    ", which no VERTEX record declares (the file declares " +
                                    std::to_string(vertex_lines_.size()) +
                                    "); declare it, or give a file of edges only");
  }

  Status error(std::size_t line, const std::string& what) const {
    return Status::Error(name_ + ":" + std::to_string(line) + ": " + what);
  }

  void tokenize(std::string_view s) {
    tokens_.clear();
    detail::appendBlankFields(s, &tokens_);
  }

  Status record(std::size_t line) {
    const std::string_view tag = tokens_[0];
    const RecordSpec* spec = findRecord(tag);
    if (format_ == GraphFormat::kAuto) {
      if (Status s = detect(tag, spec, line); !s.ok()) {
        return s;
      }
    }
    if (spec == nullptr) {
      if (format_ == GraphFormat::kG2o && isSkippedTag(tag)) {
        ++graph_.skipped_lines;
        return Status::Ok();
      }
      return unknownTag(tag, line);
    }
    if (spec->format != format_) {
      return error(line, "'" + std::string(tag) + "' is a " + formatName(spec->format) +
                             " record, but the file is read as " + formatName(format_) + " (" +
                             format_origin_ + "); the two formats cannot be mixed");
    }
    if (spec->dimension != 0) {
      if (dimension_ == 0) {
        dimension_ = spec->dimension;
        dimension_line_ = line;
        dimension_tag_ = std::string(tag);
      } else if (dimension_ != spec->dimension) {
        return error(line, std::string(tag) + " is a " + std::to_string(spec->dimension) +
                               "D record, but the graph is " + std::to_string(dimension_) +
                               "D (line " + std::to_string(dimension_line_) + ", " +
                               dimension_tag_ + "); 2D and 3D records cannot be mixed");
      }
    }
    if (spec->kind == RecordKind::kFix) {
      return fix(*spec, line);
    }
    const int found = static_cast<int>(tokens_.size()) - 1;
    if (found != spec->numbers) {
      return error(line, std::string(tag) + " expects " + std::to_string(spec->numbers) +
                             " numbers after the tag (" + std::string(spec->layout) + "), found " +
                             std::to_string(found));
    }
    has_records_ = true;
    return spec->kind == RecordKind::kVertex ? vertex(*spec, line) : edge(*spec, line);
  }

  Status detect(std::string_view tag, const RecordSpec* spec, std::size_t line) {
    if (options_.format != GraphFormat::kAuto) {
      format_ = options_.format;
      format_origin_ = "as requested by the caller";
      return Status::Ok();
    }
    if (spec != nullptr) {
      format_ = spec->format;
    } else if (isSkippedTag(tag)) {
      format_ = GraphFormat::kG2o;
    } else if (tag == "EQUIV" || tag == "VERTEX3" || tag == "EDGE3") {
      format_ = GraphFormat::kToro;
    } else {
      return error(line, "cannot detect the file format from the first record tag '" +
                             std::string(tag) +
                             "'; expected a g2o tag (VERTEX_SE2, EDGE_SE2, VERTEX_SE3:QUAT, "
                             "EDGE_SE3:QUAT, FIX) or a TORO 2D tag (VERTEX2, EDGE2)");
    }
    format_origin_ = "detected from line " + std::to_string(line) + ", " + std::string(tag);
    return Status::Ok();
  }

  Status unknownTag(std::string_view tag, std::size_t line) const {
    const std::string t(tag);
    if (tag == "EQUIV") {
      return error(line,
                   "TORO EQUIV (vertex equivalence) is not supported: merging the two "
                   "vertices changes the graph, and skipping the line would drop a "
                   "constraint");
    }
    if (tag == "VERTEX3" || tag == "EDGE3") {
      return error(line, "TORO 3D record '" + t + "' is not supported; expected TORO 2D " +
                             "(VERTEX2, EDGE2) or a g2o 3D file (VERTEX_SE3:QUAT, EDGE_SE3:QUAT)");
    }
    if (format_ == GraphFormat::kToro) {
      return error(line, "unknown record tag '" + t + "'; a TORO 2D pose graph has VERTEX2 " +
                             "and EDGE2 records");
    }
    return error(line, "unknown record tag '" + t + "'; a g2o pose graph has VERTEX_SE2, " +
                           "EDGE_SE2, VERTEX_SE3:QUAT, EDGE_SE3:QUAT and FIX records (" +
                           "ROBOTLASER1 is skipped)");
  }

  Status id(const RecordSpec& spec, int k, std::size_t line, std::uint64_t& out) const {
    const std::string_view tok = tokens_[static_cast<std::size_t>(k) + 1];
    const char* end = tok.data() + tok.size();
    auto [ptr, ec] = std::from_chars(tok.data(), end, out);
    if (ec != std::errc() || ptr != end || out > Key::kMaxIndex) {
      return error(line, std::string(spec.tag) + " field '" + fieldName(spec, k) +
                             "': expected a vertex id (an integer from 0 to 2^56-1), found '" +
                             std::string(tok) + "'");
    }
    return Status::Ok();
  }

  // Reads numbers k0 .. k0+n-1 after the tag.
  Status numbers(const RecordSpec& spec, int k0, int n, std::size_t line, double* out) const {
    for (int k = k0; k < k0 + n; ++k) {
      const std::string_view tok = tokens_[static_cast<std::size_t>(k) + 1];
      const NumberError e = toDouble(tok, out[k - k0]);
      if (e == NumberError::kNotNumber) {
        return error(line, std::string(spec.tag) + " field '" + fieldName(spec, k) +
                               "': expected a number, found '" + std::string(tok) + "'");
      }
      if (e == NumberError::kNotFinite) {
        return error(line, std::string(spec.tag) + " field '" + fieldName(spec, k) +
                               "' is not finite ('" + std::string(tok) +
                               "'); expected a finite number");
      }
    }
    return Status::Ok();
  }

  Status quaternion(const RecordSpec& spec, const double* xyzw, std::size_t line,
                    Eigen::Quaterniond& q) const {
    q = Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
    if (!(q.norm() >= kMinQuaternionNorm)) {
      return error(line, std::string(spec.tag) +
                             " quaternion (qx qy qz qw) has zero norm; expected a unit quaternion");
    }
    // The same tolerance as trajectory files (io::unitQuaternion), so optimize
    // and eval accept the same rotations.
    auto unit = unitQuaternion(xyzw[3], xyzw[0], xyzw[1], xyzw[2],
                               std::string(spec.tag) + " (qx qy qz qw) ");
    if (!unit.ok()) return error(line, unit.error());
    q = stableNormalized(q);
    return Status::Ok();
  }

  // The absurd-value bounds of GraphReadOptions on the numbers k0 .. k0+n-1
  // after the tag (`values`), pose fields or information entries.
  Status bounded(const RecordSpec& spec, int k0, int n, const double* values, double bound,
                 const char* option, std::size_t line) const {
    for (int k = 0; k < n; ++k) {
      if (std::abs(values[k]) <= bound) continue;
      std::string flag = option;  // max_abs_pose -> --max-abs-pose
      std::replace(flag.begin(), flag.end(), '_', '-');
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "' is %g, beyond the bound of %g (an absurd value; optimize --%s, "
                    "GraphReadOptions::%s)",
                    values[k], bound, flag.c_str(), option);
      return error(line, std::string(spec.tag) + " field '" + fieldName(spec, k0 + k) + buf);
    }
    return Status::Ok();
  }

  Status vertex(const RecordSpec& spec, std::size_t line) {
    std::uint64_t v = 0;
    if (Status s = id(spec, 0, line, v); !s.ok()) {
      return s;
    }
    double x[7];
    if (Status s = numbers(spec, 1, spec.numbers - 1, line, x); !s.ok()) {
      return s;
    }
    // Pose numbers: x y theta, or x y z (the quaternion has its own check).
    if (Status s = bounded(spec, 1, 3, x, options_.max_abs_pose, "max_abs_pose", line); !s.ok()) {
      return s;
    }
    if (auto [it, inserted] = vertex_lines_.emplace(v, line); !inserted) {
      return error(line, "vertex " + std::to_string(v) + " is defined twice (first at line " +
                             std::to_string(it->second) + "); expected unique vertex ids");
    }
    if (spec.dimension == 2) {
      graph_.initial.insertPose2(core::X(v), core::Pose2(x[0], x[1], x[2]));
    } else {
      Eigen::Quaterniond q;
      if (Status s = quaternion(spec, x + 3, line, q); !s.ok()) {
        return s;
      }
      graph_.initial.insertPose3(core::X(v), core::Pose3(q, Eigen::Vector3d(x[0], x[1], x[2])));
    }
    return Status::Ok();
  }

  Status edge(const RecordSpec& spec, std::size_t line) {
    PoseGraphEdge e;
    if (Status s = id(spec, 0, line, e.from); !s.ok()) {
      return s;
    }
    if (Status s = id(spec, 1, line, e.to); !s.ok()) {
      return s;
    }
    if (e.from == e.to) {
      return error(line, std::string(spec.tag) + " connects vertex " + std::to_string(e.from) +
                             " to itself (self-loop); expected two different vertices");
    }
    double x[28];
    if (Status s = numbers(spec, 2, spec.numbers - 2, line, x); !s.ok()) {
      return s;
    }
    const int info_at = spec.dimension == 2 ? 3 : 7;
    if (Status b = bounded(spec, 2, 3, x, options_.max_abs_pose, "max_abs_pose", line); !b.ok()) {
      return b;
    }
    if (Status b = bounded(spec, 2 + info_at, spec.numbers - 2 - info_at, x + info_at,
                           options_.max_abs_information, "max_abs_information", line);
        !b.ok()) {
      return b;
    }
    const std::string what =
        std::string(spec.tag) + " " + std::to_string(e.from) + " -> " + std::to_string(e.to);
    Status s;
    if (spec.dimension == 2) {
      e.z2 = core::Pose2(x[0], x[1], x[2]);
      Eigen::Matrix3d info;
      for (int k = 0; k < 6; ++k) {
        int r, c;
        if (spec.format == GraphFormat::kToro) {
          r = kToroInfoRow[k];
          c = kToroInfoCol[k];
        } else {
          r = k < 3 ? 0 : (k < 5 ? 1 : 2);
          c = k < 3 ? k : (k < 5 ? k - 2 : 2);
        }
        info(r, c) = info(c, r) = x[3 + k];
      }
      s = checkInformation<3>(info, what, line);
      e.information = info;
    } else {
      Eigen::Quaterniond q;
      if (Status qs = quaternion(spec, x + 3, line, q); !qs.ok()) {
        return qs;
      }
      e.z3 = core::Pose3(q, Eigen::Vector3d(x[0], x[1], x[2]));
      core::Matrix6d info;
      int k = 7;
      for (int r = 0; r < 6; ++r) {
        for (int c = r; c < 6; ++c) {
          info(r, c) = info(c, r) = x[k++];
        }
      }
      s = checkInformation<6>(info, what, line);
      e.information = info;
    }
    if (!s.ok()) {
      return s;
    }
    edge_vertices_.emplace(e.from, line);  // the first line naming each vertex
    edge_vertices_.emplace(e.to, line);
    graph_.edges.push_back(std::move(e));
    return Status::Ok();
  }

  // Checks positive definiteness and applies the information policy in place.
  template <int N>
  Status checkInformation(Eigen::Matrix<double, N, N>& info, const std::string& what,
                          std::size_t line) {
    const Spectrum sp = spectrum<N>(info);
    if (sp.max > 0.0 && sp.min > N * kPdRelativeTolerance * sp.max) {
      return Status::Ok();
    }
    char buf[128];
    std::snprintf(buf, sizeof buf, "smallest eigenvalue %.6g, largest %.6g", sp.min, sp.max);
    if (options_.information_policy == InformationPolicy::kReject) {
      return error(line, what + ": information matrix is not positive definite (" + buf +
                             "); expected a symmetric positive definite matrix (or pass " +
                             "--repair-information to omnimapper optimize, " +
                             "InformationPolicy::kRepair in code, to clamp its eigenvalues)");
    }
    if (!(sp.max > 0.0)) {
      return error(line, what + ": information matrix has no positive eigenvalue (" + buf +
                             "), so it cannot be repaired");
    }
    info = clampEigenvalues<N>(info, kRepairRelativeFloor * sp.max);
    graph_.repaired_edges.push_back(graph_.edges.size());
    return Status::Ok();
  }

  Status fix(const RecordSpec& spec, std::size_t line) {
    if (tokens_.size() < 2) {
      return error(line, "FIX expects one or more vertex ids after the tag, found none");
    }
    for (int k = 0; k + 1 < static_cast<int>(tokens_.size()); ++k) {
      std::uint64_t v = 0;
      if (Status s = id(spec, k, line, v); !s.ok()) {
        return s;
      }
      graph_.fixed.insert(v);
      fix_lines_.emplace(v, line);
    }
    return Status::Ok();
  }

  std::string name_;
  GraphReadOptions options_;
  GraphFormat format_ = GraphFormat::kAuto;
  std::string format_origin_;
  int dimension_ = 0;
  std::size_t dimension_line_ = 0;
  std::string dimension_tag_;
  bool has_records_ = false;
  std::vector<std::string_view> tokens_;
  std::map<std::uint64_t, std::size_t> vertex_lines_;
  std::map<std::uint64_t, std::size_t> edge_vertices_;  ///< vertex -> first edge line
  std::map<std::uint64_t, std::size_t> fix_lines_;
  PoseGraph graph_;
};

void appendNumber(std::string& out, double v) {
  char buf[40];
  const int n = std::snprintf(buf, sizeof buf, " %.17g", v);
  out.append(buf, static_cast<std::size_t>(n));
}

void appendId(std::string& out, std::uint64_t id) {
  out.push_back(' ');
  out.append(std::to_string(id));
}

int infoSize(int dimension) { return dimension == 2 ? 3 : 6; }

bool isVertexOf(const core::PoseGraph& graph, Key key, const core::Variable& v) {
  return key.chr() == 'x' && v.type().kind == (graph.dimension == 2 ? core::VariableKind::kPose2
                                                                    : core::VariableKind::kPose3);
}

Status checkWritable(const PoseGraph& graph, const core::Values& values) {
  if (graph.dimension != 2 && graph.dimension != 3) {
    return Status::Error("pose graph dimension must be 2 or 3, got " +
                         std::to_string(graph.dimension));
  }
  const int n = infoSize(graph.dimension);
  for (std::size_t i = 0; i < graph.edges.size(); ++i) {
    const auto& m = graph.edges[i].information;
    if (m.rows() != n || m.cols() != n) {
      return Status::Error("edge " + std::to_string(i) + " has a " + std::to_string(m.rows()) +
                           "x" + std::to_string(m.cols()) + " information matrix; a " +
                           std::to_string(graph.dimension) + "D graph needs " + std::to_string(n) +
                           "x" + std::to_string(n));
    }
  }
  for (const auto& [key, v] : values) {
    if (key.chr() == 'x' && v.type().isPose() && !isVertexOf(graph, key, v)) {
      return Status::Error("variable " + key.toString() + " is a " + v.type().name() +
                           " but the graph is " + std::to_string(graph.dimension) + "D");
    }
  }
  return Status::Ok();
}

}  // namespace

Result<PoseGraph> parseGraph(const std::string& text, const std::string& name,
                             const GraphReadOptions& options) {
  LineSource lines = LineSource::fromText(text, name);
  return Parser(name, options).parse(lines);
}

Result<PoseGraph> readGraphFile(const std::filesystem::path& path,
                                const GraphReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return Status::Error("cannot open '" + path.string() + "': " + std::strerror(ENOENT));
  }
  // Plain, gzip or bzip2 (graph.g2o.gz, graph.g2o.bz2), chosen by the content.
  auto lines = LineSource::open(path);
  if (!lines.ok()) return lines.status();
  return Parser(path.string(), options).parse(*lines);
}

// Output: VERTEX lines in key order, then FIX, then edges in edge order. Variables that are
// not poses named 'x' (landmarks, velocities, ...) have no record in a g2o pose graph and are
// left out. Vertex values are written from their stored parameters (not through Pose3) and
// measurements from the stored, already normalised quaternion, so that reading the output
// back reproduces every double exactly.
std::string formatG2o(const PoseGraph& graph, const core::Values* values) {
  const core::Values& vs = values != nullptr ? *values : graph.initial;
  const int n = infoSize(graph.dimension);
  std::string out;
  out.reserve(graph.edges.size() * (graph.dimension == 2 ? 200 : 600) + vs.size() * 160);
  for (const auto& [key, v] : vs) {
    if (!isVertexOf(graph, key, v)) {
      continue;
    }
    out.append(graph.dimension == 2 ? "VERTEX_SE2" : "VERTEX_SE3:QUAT");
    appendId(out, key.index());
    for (Eigen::Index k = 0; k < v.value().size(); ++k) {
      appendNumber(out, v.value()[k]);
    }
    out.push_back('\n');
  }
  for (std::uint64_t id : graph.fixed) {
    out.append("FIX");
    appendId(out, id);
    out.push_back('\n');
  }
  for (const PoseGraphEdge& e : graph.edges) {
    // A broken invariant of PoseGraph (writeG2o reports it as an error first).
    OMNIMAPPER_CHECK(e.information.rows() == n && e.information.cols() == n,
                     "formatG2o: edge {} -> {} has a {}x{} information matrix", e.from, e.to,
                     e.information.rows(), e.information.cols());
    out.append(graph.dimension == 2 ? "EDGE_SE2" : "EDGE_SE3:QUAT");
    appendId(out, e.from);
    appendId(out, e.to);
    if (graph.dimension == 2) {
      appendNumber(out, e.z2.x());
      appendNumber(out, e.z2.y());
      appendNumber(out, e.z2.theta());
    } else {
      const Eigen::Vector3d& t = e.z3.translation();
      const Eigen::Quaterniond& q = e.z3.rotation();
      for (double d : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
        appendNumber(out, d);
      }
    }
    for (int r = 0; r < n; ++r) {
      for (int c = r; c < n; ++c) {
        appendNumber(out, e.information(r, c));
      }
    }
    out.push_back('\n');
  }
  return out;
}

Status writeG2o(const std::filesystem::path& path, const PoseGraph& graph,
                const core::Values* values) {
  if (Status s = checkWritable(graph, values != nullptr ? *values : graph.initial); !s.ok()) {
    return Status::Error("cannot write '" + path.string() + "': " + s.message());
  }
  return writeFileAtomic(path, formatG2o(graph, values));
}

}  // namespace omnimapper::io
