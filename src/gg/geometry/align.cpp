#include "gg/geometry/align.h"

#include "gg/core/errors.h"

namespace gg {

MatX3d Similarity::to_frame(const MatX3d& V) const {
  return (V.rowwise() - centre) * scale;
}

MatX3d Similarity::from_frame(const MatX3d& V) const {
  return (V / scale).rowwise() + centre;
}

Similarity unit_box_frame(const MatX3d& V) {
  if (V.rows() == 0) throw InvalidInputError("cannot normalise an empty mesh");
  const Eigen::RowVector3d lo = V.colwise().minCoeff();
  const Eigen::RowVector3d hi = V.colwise().maxCoeff();
  const double longest = (hi - lo).maxCoeff();
  if (!(longest > 0.0)) throw InvalidInputError("the mesh has zero extent");
  Similarity s;
  s.centre = 0.5 * (lo + hi);
  s.scale = 2.0 / longest;
  return s;
}

}  // namespace gg
