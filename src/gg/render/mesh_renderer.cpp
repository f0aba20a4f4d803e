#include "gg/render/mesh_renderer.h"

#include "gg/core/errors.h"
#include "gg/core/parallel.h"

namespace gg {

MeshRenderer::MeshRenderer(const Eigen::Ref<const MatX3i>& F)
    : F_(F), topology_(std::make_shared<Connectivity>(build_connectivity(F))) {
  if (F_.rows() == 0) throw InvalidInputError("MeshRenderer: the mesh has no faces");
}

const std::vector<double>& MeshRenderer::forward(const Eigen::Ref<const MatX3d>& V,
                                                 const Camera& camera,
                                                 const RenderOptions& options) {
  if (F_.maxCoeff() >= V.rows() || F_.minCoeff() < 0)
    throw InvalidInputError("MeshRenderer: faces reference vertices beyond the position buffer");
  camera_ = camera;
  options_ = options;
  clip_ = clip_positions(V, camera);
  rasterizer_.rasterize(clip_, F_, camera.width, camera.height, &rast_, /*barycentrics=*/false);
  const std::size_t np = rast_.num_pixels();
  if (!options.alpha_only) {
    // Shades of the faces that cover a pixel (only those are read), in face order.
    visible_.assign(std::size_t(F_.rows()), 0);
    for (std::size_t p = 0; p < np; ++p)
      if (rast_.tri[p] >= 0) visible_[std::size_t(rast_.tri[p])] = 1;
    visible_faces_.clear();
    for (std::size_t f = 0; f < visible_.size(); ++f)
      if (visible_[f]) visible_faces_.push_back(int(f));
    shade_faces(V, F_, camera, options.shading, visible_faces_, &shade_);
  }
  color_.resize(2 * np);
  parallel_for(np, [&](std::size_t b, std::size_t e) {
    for (std::size_t p = b; p < e; ++p) {
      const int f = rast_.tri[p];
      color_[2 * p] = f < 0 || options.alpha_only ? options.background : shade_[f];
      color_[2 * p + 1] = f < 0 ? 0.0 : 1.0;
    }
  }, 8192);
  if (options.antialias)
    antialiaser_.forward(color_, 2, rast_, clip_, F_, *topology_, &image_, options.alpha_only);
  else
    image_ = color_;
  return image_;
}

void MeshRenderer::backward(const Eigen::Ref<const MatX3d>& V, const std::vector<double>& d_image,
                            MatX3d* d_V) {
  const std::size_t np = rast_.num_pixels();
  if (d_image.size() != 2 * np)
    throw InvalidInputError("MeshRenderer::backward: gradient size does not match the image");
  d_clip_.setZero(clip_.rows(), 4);
  if (options_.antialias) {
    antialiaser_.backward(color_, 2, clip_, d_image, &d_color_, &d_clip_);
  } else {
    d_color_ = d_image;
  }
  if (!options_.alpha_only) {
    Eigen::VectorXd d_shade = Eigen::VectorXd::Zero(F_.rows());
    for (std::size_t p = 0; p < np; ++p) {
      const int f = rast_.tri[p];
      if (f >= 0) d_shade[f] += d_color_[2 * p];
    }
    shade_faces_backward(V, F_, camera_, options_.shading, d_shade, d_V);
  }
  clip_positions_backward(camera_, d_clip_, d_V);
}

TargetView MeshRenderer::render(const Eigen::Ref<const MatX3d>& V, const Camera& camera,
                                const RenderOptions& options) {
  const std::vector<double>& img = forward(V, camera, options);
  TargetView t;
  t.camera = camera;
  const std::size_t np = rast_.num_pixels();
  t.rgb = RenderImage{camera.width, camera.height, 3, std::vector<double>(3 * np)};
  t.alpha = RenderImage{camera.width, camera.height, 1, std::vector<double>(np)};
  for (std::size_t p = 0; p < np; ++p) {
    for (int c = 0; c < 3; ++c) t.rgb.data[3 * p + c] = img[2 * p];
    t.alpha.data[p] = img[2 * p + 1];
  }
  return t;
}

TargetView render_target_view(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                              const Camera& camera, const RenderOptions& options) {
  MeshRenderer r(F);
  return r.render(V, camera, options);
}

}  // namespace gg
