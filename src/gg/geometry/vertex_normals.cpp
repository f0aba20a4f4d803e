#include "gg/geometry/vertex_normals.h"

#include <Eigen/Geometry>

namespace gg {

MatX3d vertex_normals(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F) {
  MatX3d N = MatX3d::Zero(V.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 * area: area weighting
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (int i = 0; i < N.rows(); ++i) {
    const double l = N.row(i).norm();
    if (l > 0) N.row(i) /= l;
  }
  return N;
}

}  // namespace gg
