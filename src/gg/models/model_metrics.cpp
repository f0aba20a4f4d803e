#include "gg/models/model_metrics.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"

namespace gg {

RenderImage to_rgb_image(const cv::Mat& bgr) {
  cv::Mat c;
  if (bgr.channels() == 1) cv::cvtColor(bgr, c, cv::COLOR_GRAY2BGR);
  else if (bgr.channels() == 4) cv::cvtColor(bgr, c, cv::COLOR_BGRA2BGR);
  else c = bgr;
  if (c.type() != CV_8UC3) throw InvalidInputError("to_rgb_image: expected an 8-bit picture");
  RenderImage im{c.cols, c.rows, 3, std::vector<double>(std::size_t(c.total()) * 3)};
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x) {
      const cv::Vec3b p = c.at<cv::Vec3b>(y, x);
      const std::size_t i = (std::size_t(y) * c.cols + x) * 3;
      for (int k = 0; k < 3; ++k) im.data[i + k] = p[2 - k] / 255.0;  // BGR -> RGB
    }
  return im;
}

cv::Mat clip_crop(const cv::Mat& bgr, int size) {
  if (bgr.empty()) throw InvalidInputError("clip_crop: empty picture");
  const double f = double(size) / std::min(bgr.cols, bgr.rows);
  cv::Mat r;
  cv::resize(bgr, r, cv::Size(std::max(size, int(std::lround(bgr.cols * f))), std::max(size, int(std::lround(bgr.rows * f)))),
             0, 0, f < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  return r(cv::Rect((r.cols - size) / 2, (r.rows - size) / 2, size, size)).clone();
}

namespace {
double cosine(const Eigen::RowVectorXd& a, const Eigen::RowVectorXd& b) {
  return a.dot(b) / (std::max(a.norm(), 1e-8) * std::max(b.norm(), 1e-8));
}
}  // namespace

std::vector<double> clip_similarities(ImageEncoder& encoder, const cv::Mat& picture,
                                      const std::vector<cv::Mat>& renders, int batch) {
  const int S = encoder.options().input_size;
  const Eigen::MatrixXd p = encoder.forward({to_rgb_image(clip_crop(picture, S))});
  std::vector<double> out;
  for (std::size_t b = 0; b < renders.size(); b += std::size_t(std::max(1, batch))) {
    std::vector<RenderImage> images;
    for (std::size_t i = b; i < std::min(renders.size(), b + std::size_t(std::max(1, batch))); ++i)
      images.push_back(to_rgb_image(clip_crop(renders[i], S)));
    const Eigen::MatrixXd E = encoder.forward(images);
    for (Eigen::Index i = 0; i < E.rows(); ++i) out.push_back(cosine(E.row(i), p.row(0)));
  }
  return out;
}

std::vector<double> lpips_distances(ImagePairMetric& metric, const std::vector<cv::Mat>& a,
                                    const std::vector<cv::Mat>& b, int batch) {
  if (a.size() != b.size()) throw InvalidInputError("lpips_distances: need as many pictures on both sides");
  std::vector<double> out;
  const std::size_t step = std::size_t(std::max(1, batch));
  for (std::size_t s = 0; s < a.size(); s += step) {
    std::vector<RenderImage> ia, ib;
    for (std::size_t i = s; i < std::min(a.size(), s + step); ++i) {
      ia.push_back(to_rgb_image(a[i]));
      ib.push_back(to_rgb_image(b[i]));
    }
    const Eigen::VectorXd d = metric.distances(ia, ib);
    out.insert(out.end(), d.data(), d.data() + d.size());
  }
  return out;
}

}  // namespace gg
