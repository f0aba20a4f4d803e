// The interface between garmentgen and its LibTorch plug-in (garmentgen-torch.so, built from
// src/gg/models/torch/): abstract backends for the two kinds of TorchScript model and the plug-in's
// one extern "C" entry point. No torch headers here: the executable includes this file, only the
// plug-in implements it, so LibTorch is loaded (dlopen) when a model is used and never before.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/models/image_encoder.h"
#include "gg/render/mesh_renderer.h"

// The interface version: raise it whenever anything in this file changes. The entry point's
// `build` string must match too, since std::string, std::vector and Eigen objects cross the
// boundary: the plug-in and the executable come from one build of garmentgen.
#define GG_MODEL_PLUGIN_ABI 1u
#define GG_MODEL_PLUGIN_BUILD "garmentgen " GG_VERSION ", C++ " __VERSION__

namespace gg {

// A loaded TorchScript image encoder (docs/MODELS.md): the torch half of ImageEncoder, which
// holds one and documents the calls. Errors are thrown as gg::Error types ("<file>: <problem>").
class ImageEncoderBackend {
 public:
  virtual ~ImageEncoderBackend() = default;
  virtual int dimension() const = 0;
  virtual Eigen::MatrixXd forward(const std::vector<RenderImage>& images, bool with_gradient) = 0;
  virtual std::vector<std::vector<double>> backward(const Eigen::MatrixXd& dL_dE) = 0;
};

// A loaded LPIPS-style pair metric: the torch half of ImagePairMetric.
class ImagePairMetricBackend {
 public:
  virtual ~ImagePairMetricBackend() = default;
  virtual Eigen::VectorXd distances(const std::vector<RenderImage>& a,
                                    const std::vector<RenderImage>& b) = 0;
};

// What the plug-in offers; one object per process, owned by the plug-in (never unloaded).
class ModelPlugin {
 public:
  virtual ~ModelPlugin() = default;
  // "LibTorch 1.13.0 (CPU)", or "(CUDA available)" when its LibTorch has CUDA and sees a device.
  virtual std::string description() const = 0;
  // Load and check a model (the contracts of docs/MODELS.md); `threads` >= 1 is LibTorch's
  // intra-op thread count. Throws IoError / InvalidInputError "<file>: <problem>".
  virtual std::unique_ptr<ImageEncoderBackend> load_image_encoder(
      const std::filesystem::path& file, const ImageEncoderOptions& options, int threads) = 0;
  virtual std::unique_ptr<ImagePairMetricBackend> load_image_pair_metric(
      const std::filesystem::path& file, int threads) = 0;
};

}  // namespace gg

extern "C" {

// C layout, so that the executable can read the versions before any C++ object crosses over.
struct GgModelPluginEntry {
  std::uint32_t abi;             // GG_MODEL_PLUGIN_ABI of the plug-in's build
  const char* build;             // GG_MODEL_PLUGIN_BUILD of the plug-in's build
  gg::ModelPlugin* (*create)();  // called only when both match the executable's
};

// The plug-in's one exported symbol (kModelPluginSymbol in load_model_plugin.h).
const GgModelPluginEntry* garmentgen_model_plugin();
}
