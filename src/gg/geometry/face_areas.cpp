#include "gg/geometry/face_areas.h"

#include <Eigen/Geometry>

namespace gg {

Eigen::VectorXd face_areas(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F) {
  Eigen::VectorXd A(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d p0 = V.row(F(f, 0));
    const Eigen::RowVector3d e1 = V.row(F(f, 1)) - p0;
    const Eigen::RowVector3d e2 = V.row(F(f, 2)) - p0;
    A(f) = 0.5 * e1.cross(e2).norm();
  }
  return A;
}

}  // namespace gg
