#include "omnimapper/plugins/scan_matching_2d.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>

namespace omnimapper::plugins::scan2d {

using core::Pose2;

Points scanToPoints(const core::LaserScan& scan, double min_range, double max_range) {
  Points out;
  out.reserve(scan.ranges.size());
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    if (!scan.valid(i)) continue;
    const double r = scan.ranges[i];
    if (r < min_range || r > max_range) continue;
    const double a = scan.angle(i);
    out.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return out;
}

Points voxelDownsample(const Points& points, double cell) {
  if (!(cell > 0.0)) return points;
  struct Acc {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
  };
  std::unordered_map<std::int64_t, std::size_t> index;
  std::vector<Acc> acc;
  for (const Eigen::Vector2d& p : points) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / cell));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / cell));
    const std::int64_t key = ix * 73856093LL ^ iy * 19349663LL;
    auto [it, inserted] = index.emplace(key, acc.size());
    if (inserted) acc.emplace_back();
    acc[it->second].sum += p;
    acc[it->second].n += 1;
  }
  Points out;
  out.reserve(acc.size());
  for (const Acc& a : acc) out.push_back(a.sum / a.n);
  return out;
}

Points transform(const Pose2& T, const Points& points) {
  Points out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) out.push_back(T * p);
  return out;
}

// ---- reference cloud ---------------------------------------------------------------

ReferenceCloud::ReferenceCloud(Points points, double normal_radius)
    : points_(std::move(points)), cell_(std::max(normal_radius, 0.05)) {
  for (std::uint32_t i = 0; i < points_.size(); ++i) {
    const auto ix = static_cast<std::int64_t>(std::floor(points_[i].x() / cell_));
    const auto iy = static_cast<std::int64_t>(std::floor(points_[i].y() / cell_));
    grid_[keyOf(ix, iy)].push_back(i);
  }
  // Normals from the covariance of each neighbourhood: the eigenvector of the
  // smaller eigenvalue, when the neighbourhood is line-like (the smaller
  // eigenvalue well below the larger) and has at least 3 points.
  normals_.assign(points_.size(), Eigen::Vector2d::Zero());
  has_normal_.assign(points_.size(), 0);
  const double r2 = normal_radius * normal_radius;
  std::vector<std::uint32_t> nb;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector2d& q = points_[i];
    const auto cx = static_cast<std::int64_t>(std::floor(q.x() / cell_));
    const auto cy = static_cast<std::int64_t>(std::floor(q.y() / cell_));
    nb.clear();
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        auto it = grid_.find(keyOf(cx + dx, cy + dy));
        if (it == grid_.end()) continue;
        for (std::uint32_t j : it->second) {
          if ((points_[j] - q).squaredNorm() <= r2) nb.push_back(j);
        }
      }
    }
    if (nb.size() < 3) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (std::uint32_t j : nb) mean += points_[j];
    mean /= static_cast<double>(nb.size());
    Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
    for (std::uint32_t j : nb) c += (points_[j] - mean) * (points_[j] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c);
    const double l0 = es.eigenvalues()(0), l1 = es.eigenvalues()(1);
    if (!(l1 > 0.0) || l0 > 0.1 * l1) continue;  // a blob or a corner, not a line
    normals_[i] = es.eigenvectors().col(0).normalized();
    has_normal_[i] = 1;
    ++num_normals_;
  }
}

template <typename Accept>
int ReferenceCloud::nearestIf(const Eigen::Vector2d& q, double radius, double* distance2,
                              Accept accept) const {
  const auto cx = static_cast<std::int64_t>(std::floor(q.x() / cell_));
  const auto cy = static_cast<std::int64_t>(std::floor(q.y() / cell_));
  const std::int64_t reach = radius <= cell_ ? 1 : 2;
  double best = radius * radius;
  int best_i = -1;
  for (std::int64_t dx = -reach; dx <= reach; ++dx) {
    for (std::int64_t dy = -reach; dy <= reach; ++dy) {
      auto it = grid_.find(keyOf(cx + dx, cy + dy));
      if (it == grid_.end()) continue;
      for (std::uint32_t j : it->second) {
        if (!accept(j)) continue;
        const double d2 = (points_[j] - q).squaredNorm();
        if (d2 <= best) {
          best = d2;
          best_i = static_cast<int>(j);
        }
      }
    }
  }
  if (distance2 != nullptr) *distance2 = best;
  return best_i;
}

int ReferenceCloud::nearestWithNormal(const Eigen::Vector2d& q, double radius,
                                      double* distance2) const {
  return nearestIf(q, radius, distance2, [this](std::uint32_t j) { return has_normal_[j] != 0; });
}

int ReferenceCloud::nearest(const Eigen::Vector2d& q, double radius, double* distance2) const {
  return nearestIf(q, radius, distance2, [](std::uint32_t) { return true; });
}

// ---- point-to-line ICP -------------------------------------------------------------

namespace {

struct Correspondence {
  Eigen::Vector2d p;  // source point (source frame)
  Eigen::Vector2d q;  // reference point
  Eigen::Vector2d n;  // reference normal
  double residual;    // n . (T p - q)
};

// Real roots of a4 x^4 + a3 x^3 + a2 x^2 + a1 x + a0 (eigenvalues of the
// companion matrix; the leading coefficient is never 0 here).
std::vector<double> quarticRealRoots(double a4, double a3, double a2, double a1, double a0) {
  Eigen::Matrix4d companion = Eigen::Matrix4d::Zero();
  companion(0, 0) = -a3 / a4;
  companion(0, 1) = -a2 / a4;
  companion(0, 2) = -a1 / a4;
  companion(0, 3) = -a0 / a4;
  companion(1, 0) = companion(2, 1) = companion(3, 2) = 1.0;
  Eigen::EigenSolver<Eigen::Matrix4d> es(companion, false);
  std::vector<double> roots;
  for (int k = 0; k < 4; ++k) {
    const std::complex<double> z = es.eigenvalues()(k);
    if (std::abs(z.imag()) <= 1e-7 * std::max(1.0, std::abs(z.real()))) roots.push_back(z.real());
  }
  return roots;
}

// The exact minimiser of sum_i (n_i . (R(theta) p_i + t - q_i))^2 + mu |x - x0|^2
// over x = (t, cos theta, sin theta) with cos^2 + sin^2 = 1 (Censi 2008, sec. IV).
// The small Tikhonov term mu keeps unconstrained directions at the current
// estimate x0 instead of letting them drift.
Pose2 solvePointToLine(const std::vector<Correspondence>& cs, std::size_t n_used, const Pose2& x0) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  Eigen::Vector4d g = Eigen::Vector4d::Zero();
  for (std::size_t k = 0; k < n_used; ++k) {
    const Correspondence& c = cs[k];
    // R p + t = Mi x with Mi = [1 0 px -py; 0 1 py px].
    Eigen::Matrix<double, 2, 4> Mi;
    Mi << 1.0, 0.0, c.p.x(), -c.p.y(), 0.0, 1.0, c.p.y(), c.p.x();
    const Eigen::Matrix2d C = c.n * c.n.transpose();
    M += Mi.transpose() * C * Mi;
    g += -2.0 * Mi.transpose() * C * c.q;
  }
  const double mu = 1e-9 * std::max(1.0, M.trace());
  const Eigen::Vector4d xprev(x0.x(), x0.y(), std::cos(x0.theta()), std::sin(x0.theta()));
  M.diagonal().array() += mu;
  g += -2.0 * mu * xprev;

  const Eigen::Matrix2d A = M.topLeftCorner<2, 2>();
  const Eigen::Matrix2d B = M.topRightCorner<2, 2>();
  const Eigen::Matrix2d D = M.bottomRightCorner<2, 2>();
  const Eigen::Vector2d gt = g.head<2>(), gr = g.tail<2>();
  const Eigen::Matrix2d Ainv = A.inverse();
  // Eliminate t: t(r) = -A^-1 (B r + gt / 2); the cost in r = (c, s) is
  // r^T S r + h^T r + const.
  const Eigen::Matrix2d S = D - B.transpose() * Ainv * B;
  const Eigen::Vector2d h = gr - B.transpose() * Ainv * gt;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (S + S.transpose()));
  const Eigen::Vector2d lam = es.eigenvalues();
  const Eigen::Vector2d hp = es.eigenvectors().transpose() * h;
  // Stationarity 2 (S + lambda I) r = -h with |r| = 1 gives, in S's eigenbasis,
  // 4 (l1 + lambda)^2 (l2 + lambda)^2 = hp1^2 (l2 + lambda)^2 + hp2^2 (l1 + lambda)^2.
  const double l1 = lam(0), l2 = lam(1), a = hp(0) * hp(0), b = hp(1) * hp(1);
  // (l1 + x)(l2 + x) = x^2 + s x + p.
  const double s = l1 + l2, p = l1 * l2;
  const double a4 = 4.0, a3 = 8.0 * s, a2 = 4.0 * (s * s + 2.0 * p) - a - b,
               a1 = 8.0 * s * p - 2.0 * a * l2 - 2.0 * b * l1,
               a0 = 4.0 * p * p - a * l2 * l2 - b * l1 * l1;
  const auto cost = [&](const Eigen::Vector2d& r) { return r.dot(S * r) + h.dot(r); };
  Eigen::Vector2d best_r(std::cos(x0.theta()), std::sin(x0.theta()));
  double best_cost = cost(best_r);
  for (double x : quarticRealRoots(a4, a3, a2, a1, a0)) {
    const Eigen::Vector2d d(l1 + x, l2 + x);
    if (std::abs(d(0)) < 1e-15 || std::abs(d(1)) < 1e-15) continue;
    Eigen::Vector2d rp(-hp(0) / (2.0 * d(0)), -hp(1) / (2.0 * d(1)));
    Eigen::Vector2d r = es.eigenvectors() * rp;
    if (!(r.norm() > 0.0)) continue;
    r.normalize();
    const double c = cost(r);
    if (c < best_cost) {
      best_cost = c;
      best_r = r;
    }
  }
  const Eigen::Vector2d t = -Ainv * (B * best_r + 0.5 * gt);
  return Pose2(t, std::atan2(best_r.y(), best_r.x()));
}

// Gathers, trims (partially sorted: the kept ones first) and returns the number kept.
std::size_t correspond(const ReferenceCloud& ref, const Points& src, const Pose2& T, double gate,
                       double trim_fraction, std::vector<Correspondence>* cs) {
  cs->clear();
  for (const Eigen::Vector2d& p : src) {
    const Eigen::Vector2d tp = T * p;
    double d2 = 0.0;
    const int j = ref.nearestWithNormal(tp, gate, &d2);
    if (j < 0) continue;
    const Eigen::Vector2d& q = ref.points()[static_cast<std::size_t>(j)];
    const Eigen::Vector2d& n = ref.normals()[static_cast<std::size_t>(j)];
    cs->push_back({p, q, n, n.dot(tp - q)});
  }
  const auto keep = static_cast<std::size_t>(
      std::ceil(trim_fraction * static_cast<double>(cs->size())));
  if (keep < cs->size()) {
    std::nth_element(cs->begin(), cs->begin() + static_cast<std::ptrdiff_t>(keep), cs->end(),
                     [](const Correspondence& a, const Correspondence& b) {
                       return std::abs(a.residual) < std::abs(b.residual);
                     });
  }
  return std::min(keep, cs->size());
}

}  // namespace

MatchResult icpPointToLine(const ReferenceCloud& reference, const Points& source,
                           const Pose2& guess, const IcpOptions& o) {
  MatchResult r;
  r.T_ref_src = guess;
  if (static_cast<int>(source.size()) < o.min_correspondences) {
    r.failure = "source has " + std::to_string(source.size()) + " points, fewer than " +
                std::to_string(o.min_correspondences);
    return r;
  }
  if (static_cast<int>(reference.numWithNormal()) < o.min_correspondences) {
    r.failure = "reference has " + std::to_string(reference.numWithNormal()) +
                " points with a line-like neighbourhood, fewer than " +
                std::to_string(o.min_correspondences);
    return r;
  }
  std::vector<Correspondence> cs;
  Pose2 T = guess;
  double gate = o.max_correspondence_distance;
  std::size_t used = 0;
  for (int it = 0; it < o.max_iterations; ++it) {
    used = correspond(reference, source, T, gate, o.trim_fraction, &cs);
    r.iterations = it + 1;
    if (static_cast<int>(used) < o.min_correspondences) {
      r.failure = "only " + std::to_string(used) + " correspondences within " +
                  std::to_string(gate) + " m";
      return r;
    }
    const Pose2 next = solvePointToLine(cs, used, T);
    const Pose2 step = T.between(next);
    T = next;
    const bool small = step.translation().norm() < o.epsilon_translation &&
                       std::abs(step.theta()) < o.epsilon_rotation;
    const bool final_gate = gate <= o.min_correspondence_distance + 1e-12;
    if (small && final_gate) break;
    gate = std::max(o.min_correspondence_distance, gate * 0.7);
  }
  // Final correspondences at the solution, for the residual and covariance.
  used = correspond(reference, source, T, o.min_correspondence_distance, o.trim_fraction, &cs);
  if (static_cast<int>(used) < o.min_correspondences) {
    r.failure = "only " + std::to_string(used) + " correspondences at the solution";
    return r;
  }
  // Gauss-Newton normal matrix of the point-to-line residuals at T:
  // d(n . (R p + t - q)) / d(x, y, theta) = (n_x, n_y, n . (R' p)), R' = dR/dtheta.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double sse = 0.0;
  const double c = std::cos(T.theta()), s = std::sin(T.theta());
  for (std::size_t k = 0; k < used; ++k) {
    const Correspondence& cr = cs[k];
    const Eigen::Vector2d dRp(-s * cr.p.x() - c * cr.p.y(), c * cr.p.x() - s * cr.p.y());
    const Eigen::Vector3d J(cr.n.x(), cr.n.y(), cr.n.dot(dRp));
    H += J * J.transpose();
    const double e = cr.n.dot(T * cr.p - cr.q);
    sse += e * e;
  }
  const double dof = std::max<double>(1.0, static_cast<double>(used) - 3.0);
  const double sigma2 = std::max(sse / dof, o.residual_sigma_floor * o.residual_sigma_floor);
  // Degeneracy on the normal matrix with rotation measured at 1 m (same units).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(H);
  const Eigen::Vector3d ev = es.eigenvalues();
  r.degenerate = !(ev(0) > o.degeneracy_ratio * ev(2));
  // Invert with the eigenvalues floored, so an unconstrained direction gets a
  // huge (not infinite, not negative) variance. A direction counts as
  // unconstrained when its eigenvalue is below the degeneracy ratio, not only
  // when it is (numerically) zero: in a corridor the noisy normals leave a
  // small but spurious information along the axis (~1e-4 of the largest
  // eigenvalue with 1 cm noise), which would otherwise give a confident
  // sigma of a few cm where nothing is observed.
  const double floor = std::max(ev(2) * 1e-12, 1e-12);
  Eigen::Vector3d inv;
  for (int k = 0; k < 3; ++k) {
    inv(k) = ev(k) > o.degeneracy_ratio * ev(2) ? 1.0 / ev(k) : 1.0 / floor;
  }
  r.covariance = sigma2 * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  r.covariance = 0.5 * (r.covariance + r.covariance.transpose());
  r.correspondences = static_cast<int>(used);
  r.rms_residual = std::sqrt(sse / static_cast<double>(used));
  std::size_t inliers = 0;
  const double gate2 = o.inlier_distance * o.inlier_distance;
  for (const Eigen::Vector2d& p : source) {
    double d2 = 0.0;
    if (reference.nearest(T * p, o.inlier_distance, &d2) >= 0 && d2 <= gate2) ++inliers;
  }
  r.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(source.size());
  r.T_ref_src = T;
  r.ok = true;
  return r;
}

// ---- correlative search ------------------------------------------------------------

CorrelativeGrid::CorrelativeGrid(const Points& reference, const CorrelativeOptions& options,
                                 double margin, std::size_t max_cells)
    : options_(options) {
  const double res = options_.resolution;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector2d& p : reference) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!(lo.x() <= hi.x())) lo = hi = Eigen::Vector2d::Zero();
  const double pad = margin + 3.0 * options_.sigma + res * options_.coarse_factor;
  lo -= Eigen::Vector2d::Constant(pad);
  hi += Eigen::Vector2d::Constant(pad);
  // The cell count in doubles first: one outlier kilometres away (or at
  // 1e308) must cost a refusal to grow, not an int overflow or gigabytes.
  const double cells = ((hi.x() - lo.x()) / res + 1.0) * ((hi.y() - lo.y()) / res + 1.0);
  if (!(cells <= static_cast<double>(std::max<std::size_t>(max_cells, 1)))) {
    const double half =
        0.5 * std::sqrt(static_cast<double>(std::max<std::size_t>(max_cells, 1))) * res;
    const Eigen::Vector2d box = Eigen::Vector2d::Constant(half - res);
    lo = lo.cwiseMax(-box);
    hi = hi.cwiseMin(box);
    if (!(lo.x() <= hi.x() && lo.y() <= hi.y())) lo = hi = Eigen::Vector2d::Zero();
    clipped_ = true;
  }
  origin_ = lo;
  width_ = static_cast<int>(std::ceil((hi.x() - lo.x()) / res)) + 1;
  height_ = static_cast<int>(std::ceil((hi.y() - lo.y()) / res)) + 1;
  fine_.assign(static_cast<std::size_t>(width_) * height_, 0.0f);
  // Stamp a Gaussian around every reference point (max, not sum: Olson eq. 5
  // scores the distance to the nearest point).
  const int k = static_cast<int>(std::ceil(3.0 * options_.sigma / res));
  const double inv2s2 = 1.0 / (2.0 * options_.sigma * options_.sigma);
  for (const Eigen::Vector2d& p : reference) {
    const double fx = std::floor((p.x() - origin_.x()) / res);
    const double fy = std::floor((p.y() - origin_.y()) / res);
    // Points off a clipped grid (or not finite) stamp nothing.
    if (!(fx >= -k && fy >= -k && fx < width_ + k && fy < height_ + k)) continue;
    const int cx = static_cast<int>(fx);
    const int cy = static_cast<int>(fy);
    for (int dy = -k; dy <= k; ++dy) {
      const int y = cy + dy;
      if (y < 0 || y >= height_) continue;
      for (int dx = -k; dx <= k; ++dx) {
        const int x = cx + dx;
        if (x < 0 || x >= width_) continue;
        const Eigen::Vector2d centre = origin_ + Eigen::Vector2d((x + 0.5) * res, (y + 0.5) * res);
        const auto v = static_cast<float>(std::exp(-(centre - p).squaredNorm() * inv2s2));
        float& cell = fine_[static_cast<std::size_t>(y) * width_ + x];
        cell = std::max(cell, v);
      }
    }
  }
  // Coarse: the max over the f x f block starting at each cell (separable
  // sliding maximum), an upper bound for every offset inside the block.
  const int f = std::max(1, options_.coarse_factor);
  std::vector<float> rows(fine_.size(), 0.0f);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      float m = 0.0f;
      for (int d = 0; d < f && x + d < width_; ++d) {
        m = std::max(m, fine_[static_cast<std::size_t>(y) * width_ + x + d]);
      }
      rows[static_cast<std::size_t>(y) * width_ + x] = m;
    }
  }
  coarse_.assign(fine_.size(), 0.0f);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      float m = 0.0f;
      for (int d = 0; d < f && y + d < height_; ++d) {
        m = std::max(m, rows[static_cast<std::size_t>(y + d) * width_ + x]);
      }
      coarse_[static_cast<std::size_t>(y) * width_ + x] = m;
    }
  }
}

bool CorrelativeGrid::cellOf(const Eigen::Vector2d& p, int* ix, int* iy) const {
  const double fx = (p.x() - origin_.x()) / options_.resolution;
  const double fy = (p.y() - origin_.y()) / options_.resolution;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return false;
  *ix = static_cast<int>(fx);
  *iy = static_cast<int>(fy);
  return true;
}

double CorrelativeGrid::fine(const Eigen::Vector2d& p) const {
  int x = 0, y = 0;
  return cellOf(p, &x, &y) ? fine_[static_cast<std::size_t>(y) * width_ + x] : 0.0;
}

double CorrelativeGrid::coarse(const Eigen::Vector2d& p) const {
  int x = 0, y = 0;
  return cellOf(p, &x, &y) ? coarse_[static_cast<std::size_t>(y) * width_ + x] : 0.0;
}

CorrelativeResult correlativeSearch(const CorrelativeGrid& grid, const Points& source,
                                    const Pose2& guess) {
  return correlativeSearch(grid, source, guess, grid.options().linear_window,
                           grid.options().angular_window);
}

CorrelativeResult correlativeSearch(const CorrelativeGrid& grid, const Points& source,
                                    const Pose2& guess, double linear_window,
                                    double angular_window) {
  CorrelativeResult out;
  out.T_ref_src = guess;
  if (source.empty()) return out;
  const CorrelativeOptions& o = grid.options();
  const double res = o.resolution;
  const int f = std::max(1, o.coarse_factor);
  // The step is set by the 90th-percentile range, not the farthest point: a
  // few long returns would otherwise make the step (and the search) several
  // times finer for no gain, since the Gaussian kernel tolerates a cell of
  // error on the outliers.
  std::vector<double> radii;
  radii.reserve(source.size());
  for (const Eigen::Vector2d& p : source) radii.push_back(p.norm());
  const std::size_t q = (radii.size() * 9) / 10;
  std::nth_element(radii.begin(), radii.begin() + static_cast<std::ptrdiff_t>(q), radii.end());
  const double max_r = radii[std::min(q, radii.size() - 1)];
  // The step that moves a point at that range by about one cell (cartographer's
  // rule, from the law of cosines).
  double dtheta = o.angular_step;
  if (!(dtheta > 0.0)) {
    dtheta = max_r > res ? std::acos(std::max(-1.0, 1.0 - res * res / (2.0 * max_r * max_r)))
                         : angular_window;
  }
  const int n_theta = std::max(0, static_cast<int>(std::ceil(angular_window / dtheta)));
  const int n_lin = static_cast<int>(std::ceil(linear_window / res));
  const double inv_n = 1.0 / static_cast<double>(source.size());

  struct Candidate {
    int a;       // angle index
    int ix, iy;  // lower-left fine offset of the block
    double bound;
  };
  // Each rotated scan is converted to grid cells once; a translation by whole
  // cells is then an integer offset (Olson 2009 sec. IV's lookup-table
  // search, as cartographer's DiscreteScan2D), so the inner loops are table
  // reads without floating-point work.
  struct Cell {
    int x, y;
  };
  std::vector<std::vector<Cell>> rotated;
  rotated.reserve(static_cast<std::size_t>(2 * n_theta + 1));
  std::vector<Candidate> candidates;
  for (int a = -n_theta; a <= n_theta; ++a) {
    const Pose2 R(guess.translation(), guess.theta() + a * dtheta);
    std::vector<Cell> cells(source.size());
    for (std::size_t k = 0; k < source.size(); ++k) {
      grid.cellIndex(R * source[k], &cells[k].x, &cells[k].y);
    }
    rotated.push_back(std::move(cells));
    const std::vector<Cell>& pts = rotated.back();
    for (int ix = -n_lin; ix <= n_lin; ix += f) {
      for (int iy = -n_lin; iy <= n_lin; iy += f) {
        double score = 0.0;
        for (const Cell& c : pts) score += grid.coarseAt(c.x + ix, c.y + iy);
        candidates.push_back({a + n_theta, ix, iy, score * inv_n});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& l, const Candidate& r) { return l.bound > r.bound; });
  double best = -1.0;
  Pose2 best_pose = guess;
  for (const Candidate& c : candidates) {
    if (c.bound <= best) break;  // no offset in this block can win
    const std::vector<Cell>& pts = rotated[static_cast<std::size_t>(c.a)];
    for (int dx = 0; dx < f && c.ix + dx <= n_lin; ++dx) {
      for (int dy = 0; dy < f && c.iy + dy <= n_lin; ++dy) {
        const Eigen::Vector2d off((c.ix + dx) * res, (c.iy + dy) * res);
        const int ox = c.ix + dx, oy = c.iy + dy;
        double score = 0.0;
        for (const Cell& p : pts) score += grid.fineAt(p.x + ox, p.y + oy);
        score *= inv_n;
        if (score > best) {
          best = score;
          best_pose = Pose2(guess.translation() + off, guess.theta() + (c.a - n_theta) * dtheta);
        }
      }
    }
  }
  out.ok = best > 0.0;
  out.T_ref_src = best_pose;
  out.score = std::max(0.0, best);
  return out;
}

}  // namespace omnimapper::plugins::scan2d
