// ImageEncoder: a TorchScript image encoder (a CLIP-family vision tower with its projection, see
// docs/MODELS.md for the contract) run in-process by LibTorch in the plug-in (load_model_plugin.h,
// loaded on the first model). garmentgen does the preprocessing: bilinear resize to the input size
// and CLIP mean/std normalisation. forward and backward side by side: the gradient of any loss of
// the embeddings w.r.t. the input pixels.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/render/mesh_renderer.h"

namespace gg {

// CLIP's per-channel normalisation (RGB), applied as (x - mean) / std to pixels in [0, 1].
inline constexpr double kClipMean[3] = {0.48145466, 0.4578275, 0.40821073};
inline constexpr double kClipStd[3] = {0.26862954, 0.26130258, 0.27577711};

struct ImageEncoderOptions {
  int input_size = 224;            // the model's input is N x 3 x input_size x input_size
  bool double_precision = false;   // run the model in float64 (finite-difference tests)
};

class ImageEncoderBackend;

class ImageEncoder {
 public:
  // Loads and checks the model: it must be a TorchScript module whose forward takes one
  // N x 3 x S x S float tensor (S = input_size, normalised as above) and returns one N x D tensor
  // (D >= 1, finite). Throws InvalidInputError "<file>: <problem>" otherwise, IoError when the
  // file cannot be read (checked before the plug-in is loaded), ModelPluginError when the LibTorch
  // plug-in cannot be loaded.
  explicit ImageEncoder(const std::filesystem::path& file, const ImageEncoderOptions& options = {});
  ~ImageEncoder();
  ImageEncoder(ImageEncoder&&) noexcept;
  ImageEncoder& operator=(ImageEncoder&&) noexcept;

  int dimension() const;  // D
  const std::filesystem::path& file() const;
  const ImageEncoderOptions& options() const;

  // images: N >= 1 RGB images (3 channels, row-major, values in [0, 1]) of one common size.
  // Returns the N by D embeddings. With with_gradient the graph is kept for backward().
  // Throws InvalidInputError on images of the wrong shape and when the model fails or returns
  // something other than N by D.
  Eigen::MatrixXd forward(const std::vector<RenderImage>& images, bool with_gradient = false);
  // For dL/dE (N by D) of the last forward(..., true): dL/d(pixel values), one vector per image in
  // its layout (row-major, 3 interleaved channels), through the normalisation and the resize.
  std::vector<std::vector<double>> backward(const Eigen::MatrixXd& dL_dE);

 private:
  std::filesystem::path file_;
  ImageEncoderOptions options_;
  std::unique_ptr<ImageEncoderBackend> backend_;  // in the plug-in
  int dimension_ = 0;
};

}  // namespace gg
