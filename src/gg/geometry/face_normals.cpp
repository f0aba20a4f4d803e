#include "gg/geometry/face_normals.h"

#include <Eigen/Geometry>

namespace gg {

MatX3d face_normals(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F) {
  MatX3d N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d p0 = V.row(F(f, 0));
    const Eigen::RowVector3d n = (V.row(F(f, 1)) - p0).cross(V.row(F(f, 2)) - p0);
    const double len = n.norm();
    N.row(f) = len > 0.0 ? Eigen::RowVector3d(n / len) : Eigen::RowVector3d::Zero();
  }
  return N;
}

}  // namespace gg
