// Supervision shading: gray Lambertian with the light at the camera, two-sided, flat per face.
// The face normal makes the shade depend on the vertex positions, which is what lets a 2D loss see
// folds and wrinkles inside the silhouette; the backward pass differentiates it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"

namespace gg {

struct ShadingOptions {
  double ambient = 0.15;  // shade = ambient + diffuse * |n . l|
  double diffuse = 0.85;
};

// Per-face shade (#F) = ambient + diffuse * |n_f . l_f| with n_f the unit face normal and l_f the
// unit direction from the face centroid to the eye (perspective) or against the viewing direction
// (orthographic). Degenerate faces get the ambient term.
Eigen::VectorXd shade_faces(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                            const Camera& camera, const ShadingOptions& options = {});

// The same for the listed faces only: writes (*shade)[f] for f in `faces` (#F entries; *shade is
// resized to #F when its size differs, other entries are left as they are).
void shade_faces(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                 const Camera& camera, const ShadingOptions& options, const std::vector<int>& faces,
                 Eigen::VectorXd* shade);

// Backward of shade_faces: adds dL/dV (#V by 3) for dL/dshade (#F).
void shade_faces_backward(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          const Camera& camera, const ShadingOptions& options,
                          const Eigen::Ref<const Eigen::VectorXd>& d_shade, MatX3d* d_V);

}  // namespace gg
