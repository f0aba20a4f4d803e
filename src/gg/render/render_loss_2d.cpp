#include "gg/render/render_loss_2d.h"

#include <cmath>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"

namespace gg {
namespace {
inline double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

void check_image(const RenderImage& img, const Camera& cam, int channels, const char* what) {
  if (img.width != cam.width || img.height != cam.height || img.channels != channels ||
      img.data.size() != std::size_t(img.width) * img.height * channels)
    throw InvalidInputError(std::string("RenderLoss2D: ") + what +
                            " does not match its camera's image size or channel count");
}
}  // namespace

RenderLoss2D::RenderLoss2D(const Eigen::Ref<const MatX3i>& F, const RenderLossOptions& options)
    : options_(options), renderers_(1, MeshRenderer(F)) {
  if (options.views < 1 || options.size < 1)
    throw InvalidInputError("RenderLoss2D: need at least one view and a positive image size");
}

std::vector<Camera> RenderLoss2D::sample_views(Rng& rng) const {
  CameraSamplerOptions c = options_.cameras;
  c.width = c.height = options_.size;
  return sample_cameras(rng, options_.views, c);
}

double RenderLoss2D::value_and_grad(const Eigen::Ref<const MatX3d>& V,
                                    const std::vector<TargetView>& targets, MatX3d* dE_dV) {
  std::vector<const TargetView*> p;
  p.reserve(targets.size());
  for (const TargetView& t : targets) p.push_back(&t);
  return value_and_grad_refs(V, p, dE_dV);
}

double RenderLoss2D::value_and_grad_refs(const Eigen::Ref<const MatX3d>& V,
                                         const std::vector<const TargetView*>& targets,
                                         MatX3d* dE_dV) {
  const std::size_t K = targets.size();
  if (K == 0) throw InvalidInputError("RenderLoss2D: no target views");
  for (const TargetView* t : targets) {
    if (!t) throw InvalidInputError("RenderLoss2D: null target view");
    check_image(t->rgb, t->camera, 3, "target RGB image");
    check_image(t->alpha, t->camera, 1, "target alpha image");
  }
  while (renderers_.size() < K) renderers_.push_back(renderers_.front());
  grads_.resize(K);
  d_images_.resize(K);
  std::vector<double> values(K, 0.0);
  const double aw = options_.alpha_weight;
  parallel_for(K, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      std::vector<double>& d_img = d_images_[k];
      const TargetView& t = *targets[k];
      MeshRenderer& r = renderers_[k];
      const std::vector<double>& img = r.forward(V, t.camera, options_.render);
      const std::size_t np = std::size_t(t.camera.width) * t.camera.height;
      const double inv = 1.0 / double(np);
      d_img.assign(2 * np, 0.0);
      double rgb_sum = 0.0, a_sum = 0.0;
      for (std::size_t p = 0; p < np; ++p) {
        const double g = img[2 * p], a = img[2 * p + 1];
        double gs = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double d = g - t.rgb.data[3 * p + c];
          rgb_sum += std::abs(d);
          gs += sign(d);
        }
        const double da = a - t.alpha.data[p];
        a_sum += std::abs(da);
        d_img[2 * p] = gs * inv / (3.0 * K);
        d_img[2 * p + 1] = sign(da) * aw * inv / K;
      }
      values[k] = (rgb_sum * inv / 3.0 + aw * a_sum * inv) / K;
      if (dE_dV) {
        grads_[k].setZero(V.rows(), 3);
        r.backward(V, d_img, &grads_[k]);
      }
    }
  }, 1);
  double E = 0.0;
  for (double v : values) E += v;
  if (dE_dV) {
    dE_dV->setZero(V.rows(), 3);
    for (std::size_t k = 0; k < K; ++k) *dE_dV += grads_[k];
  }
  return E;
}

double RenderLoss2D::silhouette_loss(const Eigen::Ref<const MatX3d>& V, const Camera& camera,
                                     const RenderImage& mask, MatX3d* grad, double* iou) {
  check_image(mask, camera, 1, "mask");
  MeshRenderer& r = renderers_.front();
  RenderOptions alpha = options_.render;  // only alpha enters this loss
  alpha.alpha_only = true;
  const std::vector<double>& img = r.forward(V, camera, alpha);
  const std::size_t np = std::size_t(camera.width) * camera.height;
  const double inv = 1.0 / double(np);
  if (d_images_.empty()) d_images_.resize(1);
  std::vector<double>& d_img = d_images_.front();
  d_img.assign(2 * np, 0.0);
  double sum = 0.0;
  std::size_t both = 0, either = 0;
  for (std::size_t p = 0; p < np; ++p) {
    const double a = img[2 * p + 1], m = mask.data[p];
    const double d = a - m;
    sum += std::abs(d);
    d_img[2 * p + 1] = sign(d) * inv;
    both += (a > 0.5) && (m > 0.5);
    either += (a > 0.5) || (m > 0.5);
  }
  if (iou) *iou = either == 0 ? 1.0 : double(both) / double(either);
  if (grad) {
    grad->setZero(V.rows(), 3);
    r.backward(V, d_img, grad);
  }
  return sum * inv;
}

}  // namespace gg
