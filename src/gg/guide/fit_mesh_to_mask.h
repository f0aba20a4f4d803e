// Placing a mesh made elsewhere (a guide from an image-to-3D tool, a mesh to texture) in a picture
// when no camera is known: the one rule every command uses, its XY bounding box fitted into the
// garment mask's bounding box.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "gg/render/image_camera.h"

namespace gg {

// The pixel_from_xy (gg/render/image_camera.h) that puts the XY bounding box of V (#V by 3, x right,
// y up) into the bounding box of mask (CV_8U, > 127 inside; pixels, y down): one uniform scale, the
// smaller of the two per-axis ratios (so the whole mesh lies inside the mask's box and touches it on
// at least one axis; both ratios agree when the proportions do), box centres matched.
// Throws InvalidInputError when the mask is empty or V has no extent in x or y.
PixelFromXy fit_mesh_to_mask(const Eigen::Ref<const Eigen::MatrixX3d>& V, const cv::Mat& mask);

}  // namespace gg
