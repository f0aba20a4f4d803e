#include "gg/models/image_pair_metric.h"

#include <algorithm>
#include <fstream>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/models/load_model_plugin.h"
#include "gg/models/model_plugin.h"

namespace gg {

ImagePairMetric::ImagePairMetric(const std::filesystem::path& file) : file_(file) {
  if (!std::ifstream(file, std::ios::binary))  // checked before LibTorch is loaded for it
    throw IoError(fmt::format("{}: cannot open the model file", file.string()));
  backend_ = load_model_plugin().load_image_pair_metric(file, std::max(1, num_threads()));
}

ImagePairMetric::~ImagePairMetric() = default;
ImagePairMetric::ImagePairMetric(ImagePairMetric&&) noexcept = default;
ImagePairMetric& ImagePairMetric::operator=(ImagePairMetric&&) noexcept = default;

const std::filesystem::path& ImagePairMetric::file() const { return file_; }

Eigen::VectorXd ImagePairMetric::distances(const std::vector<RenderImage>& a,
                                           const std::vector<RenderImage>& b) {
  return backend_->distances(a, b);
}

}  // namespace gg
