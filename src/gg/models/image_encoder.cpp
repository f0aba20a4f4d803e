#include "gg/models/image_encoder.h"

#include <algorithm>
#include <fstream>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/models/load_model_plugin.h"
#include "gg/models/model_plugin.h"

namespace gg {

ImageEncoder::ImageEncoder(const std::filesystem::path& file, const ImageEncoderOptions& options)
    : file_(file), options_(options) {
  if (options.input_size < 8) throw InvalidInputError("ImageEncoder: input_size must be >= 8");
  if (!std::ifstream(file, std::ios::binary))  // checked before LibTorch is loaded for it
    throw IoError(fmt::format("{}: cannot open the model file", file.string()));
  backend_ = load_model_plugin().load_image_encoder(file, options, std::max(1, num_threads()));
  dimension_ = backend_->dimension();
}

ImageEncoder::~ImageEncoder() = default;
ImageEncoder::ImageEncoder(ImageEncoder&&) noexcept = default;
ImageEncoder& ImageEncoder::operator=(ImageEncoder&&) noexcept = default;

int ImageEncoder::dimension() const { return dimension_; }
const std::filesystem::path& ImageEncoder::file() const { return file_; }
const ImageEncoderOptions& ImageEncoder::options() const { return options_; }

Eigen::MatrixXd ImageEncoder::forward(const std::vector<RenderImage>& images, bool with_gradient) {
  return backend_->forward(images, with_gradient);
}

std::vector<std::vector<double>> ImageEncoder::backward(const Eigen::MatrixXd& dL_dE) {
  return backend_->backward(dL_dE);
}

}  // namespace gg
