#include "gg/deform/losses/loss_helpers.h"

#include <algorithm>
#include <utility>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::loss_detail {

Eigen::Matrix<int, Eigen::Dynamic, 2> unique_edges(const Eigen::Ref<const MatX3i>& F) {
  std::vector<std::pair<int, int>> e;
  e.reserve(static_cast<std::size_t>(3 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a != b) e.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  Eigen::Matrix<int, Eigen::Dynamic, 2> E(static_cast<Eigen::Index>(e.size()), 2);
  for (std::size_t i = 0; i < e.size(); ++i) {
    E(static_cast<Eigen::Index>(i), 0) = e[i].first;
    E(static_cast<Eigen::Index>(i), 1) = e[i].second;
  }
  return E;
}

void check_faces(const Eigen::Ref<const MatX3i>& F, Eigen::Index num_vertices,
                 const std::string& who) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= num_vertices) {
        throw InvalidInputError(
            fmt::format("{}: face {} references vertex {}, but there are {} "
                        "vertices",
                        who, f, F(f, k), num_vertices));
      }
    }
  }
}

}  // namespace gg::loss_detail
