#include "gg/io/image_io.h"

#include <fstream>
#include <vector>

#include <cerrno>

#include <fmt/core.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/image_decode.h"

namespace gg {
namespace fs = std::filesystem;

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
  return decode_image_strict(read_binary_file(path), path.string(), false);
}

cv::Mat read_image_rgba(const fs::path& path) {
  cv::Mat img = decode_image_strict(read_binary_file(path), path.string(), true);
  if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2BGRA);
  return img;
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
    if (!out) throw IoError(fmt::format("{}: cannot open for writing ({})", path.string(), errno_text(errno)));
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw IoError(fmt::format("{}: write failed", path.string()));
  });
}

}  // namespace gg
