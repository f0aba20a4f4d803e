// The shared frame every stage works in: bounding-box centre at the origin, longest side 2 (the
// reference "unit size" normalisation), Y up, front facing +Z. A Similarity records how a mesh was
// brought into the frame so results can be written back in its original frame and units.
#pragma once

#include "gg/mesh/tri_mesh.h"

namespace gg {

// x_frame = scale * (x - centre); x = x_frame / scale + centre.
struct Similarity {
  Eigen::RowVector3d centre = Eigen::RowVector3d::Zero();
  double scale = 1.0;

  MatX3d to_frame(const MatX3d& V) const;
  MatX3d from_frame(const MatX3d& V) const;
};

// The similarity that puts V's bounding box centre at 0 with its longest side 2. Throws
// InvalidInputError if the box is degenerate (all points equal).
Similarity unit_box_frame(const MatX3d& V);

}  // namespace gg
