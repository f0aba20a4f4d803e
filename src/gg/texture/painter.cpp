#include "gg/texture/painter.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/core/process.h"
#include "gg/io/image_io.h"
#include "gg/texture/fill_atlas.h"

namespace gg {

cv::Mat inpaint_classical(const cv::Mat& image, const cv::Mat& to_fill, const cv::Mat& known,
                          double radius_px) {
  cv::Mat unknown = to_fill != 0;
  if (!known.empty()) unknown |= (known == 0);
  if (cv::countNonZero(unknown) == unknown.rows * unknown.cols)
    return cv::Mat(image.size(), CV_8UC3, cv::Scalar(128, 128, 128));
  if (cv::countNonZero(unknown) == 0) return image.clone();
  // Onion-peel fill in the order of Telea's fast marching (distance from the known region), each
  // pixel the mean of its already known 8-neighbours, then a blur of radius_px over the filled
  // pixels only to soften the peel's streaks.
  cv::Mat out = image.clone();
  cv::Mat known_now = unknown == 0;
  pad_atlas(&out, &known_now, out.rows + out.cols);
  const int k = 2 * std::max(1, int(std::lround(radius_px))) + 1;
  cv::Mat blurred;
  cv::blur(out, blurred, cv::Size(k, k));
  blurred.copyTo(out, unknown);
  return out;
}

cv::Mat ClassicalPainter::paint(const ViewRequest& r) {
  cv::Mat known = r.mask.clone();
  known.setTo(0, r.unpainted);
  return inpaint_classical(r.render, r.unpainted, known, radius_);
}

cv::Mat depth_to_u8(const cv::Mat& depth, const cv::Mat& mask) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi, nullptr, nullptr, mask);
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_8U);
  const double span = std::max(hi - lo, 1e-12);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      if (mask.at<uchar>(y, x))
        out.at<uchar>(y, x) =
            cv::saturate_cast<uchar>(255.0 - 191.0 * (depth.at<float>(y, x) - lo) / span);
  return out;
}

CommandPainter::CommandPainter(std::string command_template, std::filesystem::path work_dir,
                               double timeout_s, std::string option)
    : template_(std::move(command_template)), dir_(std::move(work_dir)), timeout_s_(timeout_s),
      option_(std::move(option)) {
  // Validate the template once, up front, so a typo fails before any work.
  substitute_placeholders(split_command(template_),
                          {{"render", ""}, {"mask", ""}, {"depth", ""}, {"out", ""}, {"prompt", ""}});
}

cv::Mat CommandPainter::paint(const ViewRequest& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create directory: {}", dir_.string(), ec.message()));
  const std::string stem = fmt::format("view_{:02d}", r.index);
  const auto render = dir_ / (stem + "_render.png");
  const auto mask = dir_ / (stem + "_mask.png");
  const auto depth = dir_ / (stem + "_depth.png");
  const auto out = dir_ / (stem + "_painted.png");
  std::filesystem::remove(out, ec);
  write_png(r.render, render);
  write_png(r.unpainted, mask);
  write_png(depth_to_u8(r.depth, r.mask), depth);
  const std::vector<std::string> argv = substitute_placeholders(
      split_command(template_), {{"render", render.string()}, {"mask", mask.string()},
                                 {"depth", depth.string()}, {"out", out.string()},
                                 {"prompt", r.prompt}});
  run_process_checked(argv, timeout_s_, option_);
  if (!std::filesystem::exists(out)) {
    throw InvalidInputError(
        fmt::format("{}: '{}' exited with 0 without writing its image ({{out}})", option_, argv[0]));
  }
  cv::Mat img;
  try {
    img = read_image(out);
  } catch (const InvalidInputError& e) {
    // Name the program, not the scratch file it wrote.
    std::string m = e.what();
    const std::string f = out.string() + ": ";
    if (m.rfind(f, 0) == 0) m = m.substr(f.size());
    throw InvalidInputError(fmt::format("{}: '{}' wrote an unreadable image: {}", option_, argv[0], m));
  }
  if (img.size() != r.render.size()) cv::resize(img, img, r.render.size(), 0, 0, cv::INTER_AREA);
  return img;
}

}  // namespace gg
