// The LibTorch plug-in garmentgen-torch.so (model_plugin.h): the only translation unit of garmentgen
// that includes LibTorch's headers (they take ~15 s to compile), built as a library that the
// executable loads with dlopen when a model is used. It links no garmentgen module, only torch,
// fmt and header-only code: errors, RenderImage and the interface.
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/core.h>
#include <torch/cuda.h>
#include <ATen/Parallel.h>
#include <torch/script.h>

#include "gg/core/errors.h"
#include "gg/models/image_encoder.h"
#include "gg/models/model_plugin.h"

namespace gg {
namespace {

// The first line of a c10::Error message (the rest is a C++ stack trace).
std::string first_line(const std::exception& e) {
  std::string m = e.what();
  const std::size_t n = m.find('\n');
  if (n != std::string::npos) m.resize(n);
  return m;
}

std::string shape_of(const torch::Tensor& t) {
  std::string s = "[";
  for (int64_t d = 0; d < t.dim(); ++d) s += (d ? ", " : "") + std::to_string(t.size(d));
  return s + "]";
}

// Models run on the first CUDA device when the LibTorch garmentgen was built against has CUDA and
// one is present (docs/MODELS.md), else on the CPU. Inputs and results cross over in double on
// the CPU.
torch::Device model_device() {
  return torch::cuda::is_available() ? torch::Device(torch::kCUDA, 0) : torch::Device(torch::kCPU);
}

torch::jit::Module load_module(const std::filesystem::path& file, int threads) {
  {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw IoError(fmt::format("{}: cannot open the model file", file.string()));
  }
  torch::jit::Module m;
  try {
    m = torch::jit::load(file.string(), torch::kCPU);
  } catch (const std::exception& e) {
    throw InvalidInputError(
        fmt::format("{}: not a TorchScript model ({})", file.string(), first_line(e)));
  }
  m.to(model_device());
  m.eval();
  // Only the input pixels need gradients; frozen parameters keep backward from accumulating
  // gradients the loss never uses.
  for (torch::Tensor p : m.parameters()) p.requires_grad_(false);
  at::set_num_threads(std::max(1, threads));
  return m;
}

// N RGB images (interleaved, row-major) -> N x 3 x H x W tensor.
torch::Tensor to_tensor(const std::vector<RenderImage>& images, torch::Dtype dtype, const char* what) {
  if (images.empty()) throw InvalidInputError(fmt::format("{}: no images", what));
  const int W = images.front().width, H = images.front().height;
  for (const RenderImage& im : images)
    if (im.width != W || im.height != H || im.channels != 3 || W < 1 || H < 1 ||
        im.data.size() != std::size_t(W) * H * 3)
      throw InvalidInputError(fmt::format("{}: images must be RGB and of one size", what));
  const int64_t N = int64_t(images.size());
  torch::Tensor x = torch::empty({N, H, W, 3}, torch::kDouble);
  double* p = x.data_ptr<double>();
  for (const RenderImage& im : images) p = std::copy(im.data.begin(), im.data.end(), p);
  return x.permute({0, 3, 1, 2}).contiguous().to(model_device(), dtype);
}

// --- ImageEncoder -------------------------------------------------------------------------------

class TorchImageEncoder final : public ImageEncoderBackend {
 public:
  TorchImageEncoder(const std::filesystem::path& file, const ImageEncoderOptions& options, int threads);
  int dimension() const override { return dimension_; }
  Eigen::MatrixXd forward(const std::vector<RenderImage>& images, bool with_gradient) override;
  std::vector<std::vector<double>> backward(const Eigen::MatrixXd& dL_dE) override;

 private:
  std::filesystem::path file_;
  ImageEncoderOptions options_;
  torch::jit::Module module_;
  torch::Dtype dtype_ = torch::kFloat;
  int dimension_ = 0;
  // The last forward's input (requires grad), output and image size, for backward().
  torch::Tensor input_, output_;
  int width_ = 0, height_ = 0;

  // x: N x 3 x H x W pixels in [0, 1] -> N x D (checked).
  torch::Tensor run(const torch::Tensor& x) {
    const int S = options_.input_size;
    torch::Tensor y = x;
    if (x.size(2) != S || x.size(3) != S) y = at::upsample_bilinear2d(x, {S, S}, /*align_corners=*/false);
    const torch::Tensor mean = torch::tensor({kClipMean[0], kClipMean[1], kClipMean[2]}, torch::kDouble)
                                   .to(x.device(), dtype_).view({1, 3, 1, 1});
    const torch::Tensor stdev = torch::tensor({kClipStd[0], kClipStd[1], kClipStd[2]}, torch::kDouble)
                                    .to(x.device(), dtype_).view({1, 3, 1, 1});
    y = (y - mean) / stdev;
    torch::IValue out;
    try {
      out = module_.forward({y});
    } catch (const std::exception& e) {
      throw InvalidInputError(fmt::format("{}: the model failed on a {}x3x{}x{} input ({})", file_.string(),
                                          y.size(0), S, S, first_line(e)));
    }
    if (!out.isTensor())
      throw InvalidInputError(fmt::format(
          "{}: the model returns a {}, not a tensor; an image encoder returns one N x D tensor (docs/MODELS.md)",
          file_.string(), out.tagKind()));
    torch::Tensor t = out.toTensor();
    if (t.dim() != 2 || t.size(0) != y.size(0) || t.size(1) < 1 || !t.is_floating_point())
      throw InvalidInputError(fmt::format(
          "{}: the model's output for {}x3x{}x{} input has shape {}; an image encoder returns N x D "
          "(docs/MODELS.md)",
          file_.string(), y.size(0), S, S, shape_of(t)));
    return t;
  }
};

TorchImageEncoder::TorchImageEncoder(const std::filesystem::path& f, const ImageEncoderOptions& o, int threads)
    : file_(f), options_(o) {
  if (options_.input_size < 8) throw InvalidInputError("ImageEncoder: input_size must be >= 8");
  module_ = load_module(file_, threads);
  dtype_ = options_.double_precision ? torch::kDouble : torch::kFloat;
  if (options_.double_precision) module_.to(torch::kDouble);
  // Probe with two different images: the output must be 2 x D and finite.
  torch::NoGradGuard no_grad;
  const int S = options_.input_size;
  torch::Tensor probe = torch::linspace(0.0, 1.0, 2 * 3 * S * S, torch::kDouble).view({2, 3, S, S}).to(model_device(), dtype_);
  const torch::Tensor out = run(probe);
  if (!torch::isfinite(out).all().item<bool>())
    throw InvalidInputError(fmt::format("{}: the model's output is not finite", file_.string()));
  dimension_ = int(out.size(1));
}

Eigen::MatrixXd TorchImageEncoder::forward(const std::vector<RenderImage>& images, bool with_gradient) {
  torch::Tensor x = to_tensor(images, dtype_, "ImageEncoder");
  width_ = images.front().width;
  height_ = images.front().height;
  torch::Tensor out;
  if (with_gradient) {
    x.requires_grad_(true);
    out = run(x);
    input_ = x;
    output_ = out;
  } else {
    torch::NoGradGuard no_grad;
    out = run(x);
    input_ = output_ = torch::Tensor();
  }
  if (out.size(1) != dimension_)
    throw InvalidInputError(fmt::format("{}: the embedding size changed from {} to {}", file_.string(),
                                        dimension_, out.size(1)));
  const torch::Tensor d = out.detach().to(torch::kCPU, torch::kDouble).contiguous();
  Eigen::MatrixXd E(d.size(0), d.size(1));
  const double* p = d.data_ptr<double>();
  for (Eigen::Index i = 0; i < E.rows(); ++i)
    for (Eigen::Index j = 0; j < E.cols(); ++j) E(i, j) = p[i * E.cols() + j];
  return E;
}

std::vector<std::vector<double>> TorchImageEncoder::backward(const Eigen::MatrixXd& dL_dE) {
  if (!output_.defined())
    throw InvalidInputError("ImageEncoder::backward: needs a preceding forward(images, true)");
  if (dL_dE.rows() != output_.size(0) || dL_dE.cols() != output_.size(1))
    throw InvalidInputError("ImageEncoder::backward: dL/dE must be N by D of the last forward");
  torch::Tensor g = torch::empty({dL_dE.rows(), dL_dE.cols()}, torch::kDouble);
  double* gp = g.data_ptr<double>();
  for (Eigen::Index i = 0; i < dL_dE.rows(); ++i)
    for (Eigen::Index j = 0; j < dL_dE.cols(); ++j) gp[i * dL_dE.cols() + j] = dL_dE(i, j);
  output_.backward(g.to(output_.device(), output_.scalar_type()));
  const torch::Tensor grad = input_.grad();
  input_ = output_ = torch::Tensor();
  // N x 3 x H x W -> per image, row-major interleaved RGB.
  const torch::Tensor hwc = grad.permute({0, 2, 3, 1}).to(torch::kCPU, torch::kDouble).contiguous();
  const double* p = hwc.data_ptr<double>();
  const std::size_t per = std::size_t(width_) * height_ * 3;
  std::vector<std::vector<double>> out(std::size_t(hwc.size(0)));
  for (std::size_t i = 0; i < out.size(); ++i) out[i].assign(p + i * per, p + (i + 1) * per);
  return out;
}

// --- ImagePairMetric ----------------------------------------------------------------------------

class TorchImagePairMetric final : public ImagePairMetricBackend {
 public:
  TorchImagePairMetric(const std::filesystem::path& file, int threads);
  Eigen::VectorXd distances(const std::vector<RenderImage>& a, const std::vector<RenderImage>& b) override;

 private:
  std::filesystem::path file_;
  torch::jit::Module module_;

  torch::Tensor run(const torch::Tensor& a, const torch::Tensor& b) {
    torch::IValue out;
    try {
      out = module_.forward({a * 2.0 - 1.0, b * 2.0 - 1.0});
    } catch (const std::exception& e) {
      throw InvalidInputError(fmt::format("{}: the model failed on two {}x3x{}x{} inputs ({})", file_.string(),
                                          a.size(0), a.size(2), a.size(3), first_line(e)));
    }
    if (!out.isTensor())
      throw InvalidInputError(fmt::format(
          "{}: the model returns a {}, not a tensor; an LPIPS model returns N distances (docs/MODELS.md)",
          file_.string(), out.tagKind()));
    torch::Tensor t = out.toTensor();
    if (t.numel() != a.size(0) || !t.is_floating_point())
      throw InvalidInputError(fmt::format(
          "{}: the model's output for two {}x3xHxW inputs has shape {}; an LPIPS model returns N "
          "distances (docs/MODELS.md)",
          file_.string(), a.size(0), shape_of(t)));
    return t.reshape({-1}).to(torch::kCPU, torch::kDouble);
  }
};

TorchImagePairMetric::TorchImagePairMetric(const std::filesystem::path& f, int threads) : file_(f) {
  module_ = load_module(file_, threads);
  torch::NoGradGuard no_grad;
  const torch::Tensor a = torch::linspace(0.0, 1.0, 2 * 3 * 64 * 64).view({2, 3, 64, 64}).to(model_device());
  const torch::Tensor d = run(a, a.flip({3}));
  if (!torch::isfinite(d).all().item<bool>())
    throw InvalidInputError(fmt::format("{}: the model's output is not finite", file_.string()));
}

Eigen::VectorXd TorchImagePairMetric::distances(const std::vector<RenderImage>& a, const std::vector<RenderImage>& b) {
  if (a.size() != b.size()) throw InvalidInputError("ImagePairMetric: need as many images on both sides");
  const torch::Tensor ta = to_tensor(a, torch::kFloat, "ImagePairMetric");
  const torch::Tensor tb = to_tensor(b, torch::kFloat, "ImagePairMetric");
  if (ta.sizes() != tb.sizes()) throw InvalidInputError("ImagePairMetric: both sides must have one image size");
  torch::NoGradGuard no_grad;
  const torch::Tensor d = run(ta, tb).contiguous();
  Eigen::VectorXd out(d.numel());
  for (Eigen::Index i = 0; i < out.size(); ++i) out[i] = d.data_ptr<double>()[i];
  return out;
}

// --- the plug-in -------------------------------------------------------------------------------

class TorchModelPlugin final : public ModelPlugin {
 public:
  std::string description() const override {
    return fmt::format("LibTorch {} ({})", GG_TORCH_VERSION, torch::cuda::is_available() ? "CUDA available" : "CPU");
  }
  std::unique_ptr<ImageEncoderBackend> load_image_encoder(const std::filesystem::path& file,
                                                          const ImageEncoderOptions& options, int threads) override {
    return std::make_unique<TorchImageEncoder>(file, options, threads);
  }
  std::unique_ptr<ImagePairMetricBackend> load_image_pair_metric(const std::filesystem::path& file,
                                                                 int threads) override {
    return std::make_unique<TorchImagePairMetric>(file, threads);
  }
};

gg::ModelPlugin* create_plugin() {
  static TorchModelPlugin plugin;
  return &plugin;
}

}  // namespace
}  // namespace gg

extern "C" __attribute__((visibility("default"))) const GgModelPluginEntry* garmentgen_model_plugin() {
  static const GgModelPluginEntry entry{GG_MODEL_PLUGIN_ABI, GG_MODEL_PLUGIN_BUILD, &gg::create_plugin};
  return &entry;
}
