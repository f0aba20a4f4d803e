#include "gg/mesh/weld.h"

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace gg {
namespace {

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::int64_t v : c) {
      h ^= static_cast<std::uint64_t>(v) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

}  // namespace

WeldResult weld_positions(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          double tol) {
  const Eigen::Index n = V.rows();
  WeldResult r;
  r.map.resize(n);
  if (n == 0) {
    r.F = F;
    return r;
  }
  const double diag = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const double eps = tol * diag;
  const double eps2 = eps * eps;
  // Cells of size eps (a large size when eps is 0 so that only exact matches meet in a cell).
  const double cell = eps > 0 ? eps : std::max(diag, 1.0);
  using Key = std::array<std::int64_t, 3>;
  std::unordered_map<Key, std::vector<int>, CellHash> grid;
  grid.reserve(static_cast<std::size_t>(n));
  std::vector<int> reps;  // original index of each welded vertex
  reps.reserve(static_cast<std::size_t>(n));
  auto key_of = [&](const Eigen::RowVector3d& p) {
    return Key{static_cast<std::int64_t>(std::floor(p.x() / cell)),
               static_cast<std::int64_t>(std::floor(p.y() / cell)),
               static_cast<std::int64_t>(std::floor(p.z() / cell))};
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::RowVector3d p = V.row(i);
    const Key k = key_of(p);
    int found = -1;
    const int reach = eps > 0 ? 1 : 0;
    for (int dx = -reach; dx <= reach; ++dx) {
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dz = -reach; dz <= reach; ++dz) {
          auto it = grid.find(Key{k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (int w : it->second) {
            const double d2 = (V.row(reps[w]) - p).squaredNorm();
            if (eps > 0 ? d2 <= eps2 : d2 == 0.0) {
              if (found < 0 || w < found) found = w;
            }
          }
        }
      }
    }
    if (found < 0) {
      found = static_cast<int>(reps.size());
      reps.push_back(static_cast<int>(i));
      grid[k].push_back(found);
    }
    r.map(i) = found;
  }
  r.V.resize(static_cast<Eigen::Index>(reps.size()), 3);
  for (std::size_t w = 0; w < reps.size(); ++w) r.V.row(static_cast<Eigen::Index>(w)) = V.row(reps[w]);
  r.F.resize(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int v = F(f, c);
      r.F(f, c) = (v >= 0 && v < n) ? r.map(v) : v;
    }
  }
  r.num_merged = static_cast<int>(n - r.V.rows());
  return r;
}

}  // namespace gg
