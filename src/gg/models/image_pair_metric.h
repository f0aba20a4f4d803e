// ImagePairMetric: a TorchScript perceptual distance between two images (an LPIPS-style network,
// see docs/MODELS.md for the contract), run in-process by LibTorch in the plug-in
// (load_model_plugin.h); used by `evaluate --lpips-model`.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gg/render/mesh_renderer.h"

namespace gg {

class ImagePairMetricBackend;

class ImagePairMetric {
 public:
  // The model's forward takes two N x 3 x H x W float tensors with values in [-1, 1] (LPIPS'
  // convention) and returns N distances (any shape with N elements, e.g. N x 1 x 1 x 1).
  // Checked on load with 2 x 3 x 64 x 64 inputs; throws InvalidInputError "<file>: <problem>",
  // IoError when the file cannot be read, ModelPluginError when the plug-in cannot be loaded.
  explicit ImagePairMetric(const std::filesystem::path& file);
  ~ImagePairMetric();
  ImagePairMetric(ImagePairMetric&&) noexcept;
  ImagePairMetric& operator=(ImagePairMetric&&) noexcept;

  const std::filesystem::path& file() const;

  // a, b: N RGB images each (3 channels, values in [0, 1], all of one size); returns the N
  // distances d(a_i, b_i). Pixels are mapped to [-1, 1] by garmentgen.
  Eigen::VectorXd distances(const std::vector<RenderImage>& a, const std::vector<RenderImage>& b);

 private:
  std::filesystem::path file_;
  std::unique_ptr<ImagePairMetricBackend> backend_;  // in the plug-in
};

}  // namespace gg
