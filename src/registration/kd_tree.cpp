#include "omnimapper/registration/kd_tree.h"

#include <limits>
#include <nanoflann.hpp>

namespace omnimapper::registration {

namespace {

// nanoflann's dataset interface over a raw buffer: the pointer, not the
// vector, so moving the owning vector keeps the tree valid.
struct Adaptor {
  const Eigen::Vector3d* data = nullptr;
  std::size_t n = 0;
  std::size_t kdtree_get_point_count() const { return n; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return data[i][static_cast<int>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box& /*bb*/) const {
    return false;  // let nanoflann compute it
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>,
                                                 Adaptor, 3, std::size_t>;

}  // namespace

struct KdTree::Impl {
  Adaptor adaptor;
  std::unique_ptr<Tree> tree;
};

KdTree::KdTree(const Points& points) : impl_(std::make_unique<Impl>()) {
  impl_->adaptor.data = points.data();
  impl_->adaptor.n = points.size();
  if (!points.empty()) {
    // Leaf size 10: small leaves favour the single-nearest queries of the
    // ICP inner loop over build time (10 to 32 were within noise on the
    // lidar pair; nanoflann's default of 10 is kept).
    impl_->tree = std::make_unique<Tree>(3, impl_->adaptor,
                                         nanoflann::KDTreeSingleIndexAdaptorParams(10));
    impl_->tree->buildIndex();
  }
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return impl_->adaptor.n; }

bool KdTree::nearest(const Eigen::Vector3d& query, double max_sq_dist, std::size_t* index,
                     double* sq_dist) const {
  if (!impl_->tree) return false;
  std::size_t i = 0;
  double d = std::numeric_limits<double>::max();
  nanoflann::KNNResultSet<double, std::size_t> result(1);
  result.init(&i, &d);
  // Start with the radius as the worst accepted distance so the search
  // prunes every branch farther than it (KNNResultSet::worstDist reads it).
  d = max_sq_dist;
  impl_->tree->findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (result.size() == 0 || d > max_sq_dist) return false;
  *index = i;
  *sq_dist = d;
  return true;
}

void KdTree::knn(const Eigen::Vector3d& query, std::size_t k, std::vector<std::size_t>* indices,
                 std::vector<double>* sq_dists) const {
  indices->clear();
  sq_dists->clear();
  if (!impl_->tree || k == 0) return;
  k = std::min(k, impl_->adaptor.n);
  indices->resize(k);
  sq_dists->resize(k);
  const std::size_t found = impl_->tree->knnSearch(query.data(), k, indices->data(), sq_dists->data());
  indices->resize(found);
  sq_dists->resize(found);
}

}  // namespace omnimapper::registration
