#include "gg/models/embedding_term.h"

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/core/rng.h"
#include "gg/models/cosine_distance.h"

namespace gg {
namespace {

RenderImage rgb_of(const std::vector<double>& shade_alpha, int width, int height) {
  RenderImage im{width, height, 3, std::vector<double>(std::size_t(width) * height * 3)};
  for (std::size_t p = 0; p < std::size_t(width) * height; ++p)
    for (int c = 0; c < 3; ++c) im.data[3 * p + c] = shade_alpha[2 * p];
  return im;
}

}  // namespace

EmbeddingTerm::EmbeddingTerm(std::shared_ptr<ImageEncoder> encoder, const Eigen::Ref<const MatX3i>& F,
                             const Eigen::Ref<const MatX3d>& G, const Eigen::Ref<const MatX3i>& GF,
                             const EmbeddingTermOptions& options)
    : LossTerm("embed", LossDomain::kPositions),
      encoder_(std::move(encoder)),
      options_(options),
      renderers_(1, MeshRenderer(F)) {
  if (!encoder_) throw InvalidInputError("embed term: no image encoder");
  if (options.views < 1 || options.size < 8 || options.bank < 1)
    throw InvalidInputError("embed term: need views >= 1, size >= 8 and bank >= 1");
  CameraSamplerOptions c = options.cameras;
  c.width = c.height = options.size;
  Rng rng(options.seed);
  cameras_ = sample_cameras(rng, options.bank, c);
  MeshRenderer guide_renderer(GF);
  std::vector<RenderImage> images;
  for (const Camera& cam : cameras_)
    images.push_back(rgb_of(guide_renderer.forward(G, cam, options.render), cam.width, cam.height));
  // Embedded in batches of `views` so memory stays that of one evaluation.
  guide_.resize(0, 0);
  for (std::size_t b = 0; b < images.size(); b += std::size_t(options.views)) {
    const std::size_t e = std::min(images.size(), b + std::size_t(options.views));
    const Eigen::MatrixXd part =
        encoder_->forward(std::vector<RenderImage>(images.begin() + long(b), images.begin() + long(e)));
    if (guide_.size() == 0) guide_.resize(Eigen::Index(images.size()), part.cols());
    guide_.middleRows(Eigen::Index(b), part.rows()) = part;
  }
}

std::vector<RenderImage> EmbeddingTerm::render(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& views) {
  const std::size_t K = views.size();
  if (K == 0) throw InvalidInputError("embed term: no views");
  for (int v : views)
    if (v < 0 || v >= int(cameras_.size())) throw InvalidInputError("embed term: view index out of range");
  while (renderers_.size() < K) renderers_.push_back(renderers_.front());
  std::vector<RenderImage> images(K);
  parallel_for(K, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const Camera& cam = cameras_[std::size_t(views[k])];
      images[k] = rgb_of(renderers_[k].forward(V, cam, options_.render), cam.width, cam.height);
    }
  }, 1);
  return images;
}

double EmbeddingTerm::loss(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& views, MatX3d* grad) {
  const std::vector<RenderImage> images = render(V, views);
  const Eigen::MatrixXd E = encoder_->forward(images, grad != nullptr);
  Eigen::MatrixXd T(E.rows(), E.cols());
  for (std::size_t k = 0; k < views.size(); ++k) T.row(Eigen::Index(k)) = guide_.row(views[k]);
  Eigen::MatrixXd dE;
  const double L = cosine_distance_loss(E, T, grad ? &dE : nullptr);
  if (!grad) return L;
  const std::vector<std::vector<double>> d_rgb = encoder_->backward(dE);
  const std::size_t K = views.size();
  std::vector<MatX3d> grads(K);
  parallel_for(K, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      // The encoder sees the shade in all three channels: its gradient is the channels' sum.
      const std::size_t np = d_rgb[k].size() / 3;
      std::vector<double> d_img(2 * np, 0.0);
      for (std::size_t p = 0; p < np; ++p) d_img[2 * p] = d_rgb[k][3 * p] + d_rgb[k][3 * p + 1] + d_rgb[k][3 * p + 2];
      grads[k].setZero(V.rows(), 3);
      renderers_[k].backward(V, d_img, &grads[k]);
    }
  }, 1);
  grad->setZero(V.rows(), 3);
  for (const MatX3d& g : grads) *grad += g;  // in view order: independent of the thread count
  return L;
}

double EmbeddingTerm::value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) {
  if (!state.rng) throw InvalidInputError("embed term: needs a random stream to draw its views");
  std::vector<int> views;
  for (int k = 0; k < options_.views; ++k) views.push_back(int(state.rng->next() % cameras_.size()));
  const double w = state.weight("embed");
  const double L = loss(state.V, views, grad);
  log["embed"] = L;
  if (grad) *grad *= w;
  return w * L;
}

TermFactory embedding_term_factory(std::shared_ptr<ImageEncoder> encoder) {
  return [encoder](const TermContext& c) {
    EmbeddingTermOptions o;
    o.views = c.config.views;
    o.size = c.config.view_size;
    o.seed = c.config.seed ^ 0x51ed2701f3a5c4b9ull;
    std::vector<std::unique_ptr<LossTerm>> terms;
    terms.push_back(std::make_unique<EmbeddingTerm>(encoder, c.F, c.G, c.GF, o));
    return terms;
  };
}

}  // namespace gg
