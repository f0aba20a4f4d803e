#include "gg/io/image_io.h"

#include <fstream>
#include <vector>

#include <fmt/core.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

void check_readable(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw IoError(fmt::format("{}: cannot open image (no such file)", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open image", path.string()));
}

}  // namespace

cv::Mat to_8bit(const cv::Mat& img) {
  if (img.depth() == CV_8U) return img;
  cv::Mat out;
  if (img.depth() == CV_16U) {
    img.convertTo(out, CV_8U, 1.0 / 257.0);
  } else if (img.depth() == CV_32F || img.depth() == CV_64F) {
    img.convertTo(out, CV_8U, 255.0);
  } else {
    img.convertTo(out, CV_8U);
  }
  return out;
}

cv::Mat read_image(const fs::path& path) {
  check_readable(path);
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (img.empty()) {
    throw InvalidInputError(fmt::format("{}: not a readable image", path.string()));
  }
  return img;
}

cv::Mat read_image_rgba(const fs::path& path) {
  check_readable(path);
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (img.empty()) {
    throw InvalidInputError(fmt::format("{}: not a readable image", path.string()));
  }
  img = to_8bit(img);
  cv::Mat out;
  switch (img.channels()) {
    case 1: cv::cvtColor(img, out, cv::COLOR_GRAY2BGRA); break;
    case 3: cv::cvtColor(img, out, cv::COLOR_BGR2BGRA); break;
    case 4: out = img; break;
    default:
      throw InvalidInputError(
          fmt::format("{}: unsupported number of channels ({})", path.string(), img.channels()));
  }
  return out;
}

void write_png(const cv::Mat& image, const fs::path& path) {
  if (image.empty()) throw InvalidInputError(fmt::format("{}: empty image", path.string()));
  cv::Mat img = image;
  if (img.depth() != CV_8U && img.depth() != CV_16U) img = to_8bit(img);
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".png", img, bytes);
  } catch (const cv::Exception& e) {
    throw InvalidInputError(fmt::format("{}: cannot encode image as PNG ({})", path.string(),
                                        e.what()));
  }
  if (!ok) throw IoError(fmt::format("{}: PNG encoding failed", path.string()));
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw IoError(fmt::format("{}: cannot open for writing", path.string()));
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw IoError(fmt::format("{}: write failed", path.string()));
  });
}

}  // namespace gg
