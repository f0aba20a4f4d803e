// Nearest-neighbour queries against a fixed point set (nanoflann KD-tree underneath), for
// evaluation metrics that need point-to-set distances.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

class NearestPoints {
 public:
  // P: #P by 3 points (copied); throws InvalidInputError when empty.
  explicit NearestPoints(const Eigen::Ref<const MatX3d>& P);
  ~NearestPoints();
  NearestPoints(NearestPoints&&) noexcept;
  NearestPoints& operator=(NearestPoints&&) noexcept;

  // For each row of Q: the squared distance to the nearest point of P (#Q), in parallel.
  Eigen::VectorXd squared_distances(const Eigen::Ref<const MatX3d>& Q) const;

  // All pairs (i, j), i < j, of points of P closer than `radius`, sorted.
  std::vector<std::pair<int, int>> pairs_within(double radius) const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

}  // namespace gg
