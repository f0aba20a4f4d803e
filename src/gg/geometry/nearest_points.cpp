#include "gg/geometry/nearest_points.h"

#include <algorithm>
#include <cstdint>

#include <nanoflann.hpp>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"

namespace gg {

struct NearestPoints::Index {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> P;
  // nanoflann dataset interface.
  std::size_t kdtree_get_point_count() const { return std::size_t(P.rows()); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return P(Eigen::Index(i), Eigen::Index(d)); }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<
      nanoflann::L2_Simple_Adaptor<double, Index, double, std::uint32_t>, Index, 3, std::uint32_t>;
  std::unique_ptr<Tree> tree;
};

NearestPoints::NearestPoints(const Eigen::Ref<const MatX3d>& P) : index_(std::make_unique<Index>()) {
  if (P.rows() == 0) throw InvalidInputError("nearest points: empty point set");
  index_->P = P;
  index_->tree = std::make_unique<Index::Tree>(3, *index_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  index_->tree->buildIndex();
}

NearestPoints::~NearestPoints() = default;
NearestPoints::NearestPoints(NearestPoints&&) noexcept = default;
NearestPoints& NearestPoints::operator=(NearestPoints&&) noexcept = default;

Eigen::VectorXd NearestPoints::squared_distances(const Eigen::Ref<const MatX3d>& Q) const {
  Eigen::VectorXd d(Q.rows());
  parallel_for(std::size_t(Q.rows()), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double q[3] = {Q(Eigen::Index(i), 0), Q(Eigen::Index(i), 1), Q(Eigen::Index(i), 2)};
      std::uint32_t idx = 0;
      double dist = 0.0;
      nanoflann::KNNResultSet<double, std::uint32_t> rs(1);
      rs.init(&idx, &dist);
      index_->tree->findNeighbors(rs, q, nanoflann::SearchParams());
      d(Eigen::Index(i)) = dist;
    }
  }, 256);
  return d;
}

std::vector<std::pair<int, int>> NearestPoints::pairs_within(double radius) const {
  const Eigen::Index n = index_->P.rows();
  const std::size_t chunk = 512;
  std::vector<std::vector<std::pair<int, int>>> found(num_chunks(std::size_t(n), chunk));
  parallel_chunks(std::size_t(n), chunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    std::vector<std::pair<std::uint32_t, double>> matches;
    for (std::size_t i = b; i < e; ++i) {
      const double q[3] = {index_->P(Eigen::Index(i), 0), index_->P(Eigen::Index(i), 1),
                           index_->P(Eigen::Index(i), 2)};
      matches.clear();
      index_->tree->radiusSearch(q, radius * radius, matches, nanoflann::SearchParams(32, 0.0, false));
      for (const auto& [j, d2] : matches) {
        if (j > i && d2 < radius * radius) found[c].emplace_back(int(i), int(j));
      }
    }
    std::sort(found[c].begin(), found[c].end());
  });
  std::vector<std::pair<int, int>> pairs;
  for (auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
  return pairs;
}

}  // namespace gg
