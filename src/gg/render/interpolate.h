// interpolate: vertex attributes to pixels through the barycentrics of rasterize. Attributes have
// their own index buffer (UVs and normals are split at seams while positions are not); the
// backward pass gives gradients for both the attributes and the barycentrics.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/render/rasterize.h"

namespace gg {

using MatXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;

// attr: #A by C attributes; attr_F: #F by 3 indices into attr, face by face matching the F given
// to rasterize. Returns C values per pixel (row-major, interleaved); 0 for background pixels.
std::vector<double> interpolate(const Eigen::Ref<const MatXd>& attr,
                                const Eigen::Ref<const MatX3i>& attr_F, const RasterOutput& rast);

// Backward of interpolate. d_out: C per pixel. Adds dL/dattr to *d_attr (#A by C, sized by the
// caller) when it is not null, and writes dL/d(u, v) (2 per pixel) to *d_bary when not null.
void interpolate_backward(const Eigen::Ref<const MatXd>& attr,
                          const Eigen::Ref<const MatX3i>& attr_F, const RasterOutput& rast,
                          const std::vector<double>& d_out, MatXd* d_attr,
                          std::vector<double>* d_bary);

}  // namespace gg
