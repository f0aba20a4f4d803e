#include "gg/geometry/umbrella_smooth.h"

#include "gg/core/errors.h"

namespace gg {

MatX3d umbrella_smooth(const Eigen::Ref<const MatX3d>& V, const Connectivity& c,
                       const std::vector<bool>& fixed, int passes) {
  const int nv = static_cast<int>(V.rows());
  if (c.num_vertices != nv || static_cast<int>(fixed.size()) != nv) {
    throw InvalidInputError("umbrella_smooth: positions, flags and connectivity disagree on #V");
  }
  MatX3d P = V;
  for (int pass = 0; pass < passes; ++pass) {
    MatX3d W = P;
    for (int v = 0; v < nv; ++v) {
      const int b = c.neighbor_start[v], e = c.neighbor_start[v + 1];
      if (fixed[static_cast<std::size_t>(v)] || b == e) continue;
      Eigen::RowVector3d s = Eigen::RowVector3d::Zero();
      for (int i = b; i < e; ++i) s += P.row(c.neighbors[i]);
      W.row(v) = s / static_cast<double>(e - b);
    }
    P.swap(W);
  }
  return P;
}

}  // namespace gg
