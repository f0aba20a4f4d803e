#include "gg/guide/load_image.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <fstream>
#include <iterator>
#include <limits>
#include <vector>

#include <fmt/core.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/image_decode.h"
#include "gg/io/image_io.h"

// Only the header parsers are needed; static linkage keeps this copy of stb_image private to this
// file (TinyGLTF may carry its own).
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_NO_STDIO
#include <stb_image.h>

namespace gg {
namespace fs = std::filesystem;

namespace {

void check_dimensions(const fs::path& path, double w, double h, const char* what) {
  if (w * h > kMaxImagePixels) {
    throw InvalidInputError(fmt::format(
        "{}: image is {}x{} ({:.0f} megapixels{}); at most {:.0f} megapixels are accepted",
        path.string(), w, h, w * h / 1e6, what, kMaxImagePixels / 1e6));
  }
  if (w < kMinImageSide || h < kMinImageSide) {
    throw InvalidInputError(
        fmt::format("{}: image is {}x{}{}; at least {} pixels on each side are needed",
                    path.string(), w, h, what, kMinImageSide));
  }
}

// The 8 EXIF orientations as transforms of the stored image; index 0 is the identity.
cv::Mat orient(const cv::Mat& m, int k) {
  cv::Mat out;
  switch (k) {
    case 0: out = m; break;
    case 1: cv::flip(m, out, 1); break;
    case 2: cv::rotate(m, out, cv::ROTATE_180); break;
    case 3: cv::flip(m, out, 0); break;
    case 4: cv::transpose(m, out); break;
    case 5: cv::rotate(m, out, cv::ROTATE_90_CLOCKWISE); break;
    case 6: cv::transpose(m, out); cv::flip(out, out, -1); break;
    default: cv::rotate(m, out, cv::ROTATE_90_COUNTERCLOCKWISE); break;
  }
  return out;
}

uint32_t be16(const unsigned char* p) { return (uint32_t(p[0]) << 8) | p[1]; }
uint32_t be32(const unsigned char* p) { return (be16(p) << 16) | be16(p + 2); }

// Width and height from a PNG or JPEG header (stb_image refuses to report sizes it considers too
// large, which are exactly the ones to refuse with a clear message). False when not recognised.
bool header_size(const std::vector<unsigned char>& b, double* w, double* h) {
  static const unsigned char png_sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (b.size() >= 24 && std::equal(png_sig, png_sig + 8, b.begin()) &&
      std::equal(b.begin() + 12, b.begin() + 16, "IHDR")) {
    *w = be32(&b[16]);
    *h = be32(&b[20]);
    return true;
  }
  if (b.size() >= 4 && b[0] == 0xFF && b[1] == 0xD8) {
    size_t i = 2;
    while (i + 4 <= b.size()) {
      if (b[i] != 0xFF) return false;
      const unsigned char m = b[i + 1];
      if (m == 0xFF) {  // fill byte
        ++i;
        continue;
      }
      if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {
        i += 2;
        continue;
      }
      const size_t len = be16(&b[i + 2]);
      const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
      if (sof && i + 9 <= b.size()) {
        *h = be16(&b[i + 5]);
        *w = be16(&b[i + 7]);
        return true;
      }
      if (m == 0xDA || m == 0xD9 || len < 2) return false;
      i += 2 + len;
    }
  }
  return false;
}

}  // namespace

GarmentImage load_garment_image(const fs::path& path) {
  const std::vector<unsigned char> bytes = read_binary_file(path);
  if (bytes.empty()) {
    throw InvalidInputError(fmt::format("{}: not an image (the file is empty)", path.string()));
  }
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    throw InvalidInputError(fmt::format("{}: file too large for an image", path.string()));
  }
  // Header check first: a 30000x30000 PNG is a few bytes on disk but gigabytes decoded. Formats
  // stb does not parse (TIFF, WebP, ...) are size-checked after decoding.
  double header_w = 0.0, header_h = 0.0;
  if (header_size(bytes, &header_w, &header_h)) check_dimensions(path, header_w, header_h, "");
  int hw = 0, hh = 0, hc = 0;
  if (stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &hw, &hh, &hc) != 0) {
    check_dimensions(path, hw, hh, "");
  } else if (const char* why = stbi_failure_reason();
             why != nullptr && std::string(why).find("large") != std::string::npos) {
    throw InvalidInputError(fmt::format(
        "{}: image dimensions in the header are too large ({}); at most {:.0f} megapixels are "
        "accepted",
        path.string(), why, kMaxImagePixels / 1e6));
  }

  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U,
                       const_cast<unsigned char*>(bytes.data()));
  GarmentImage out;
  out.path = path;
  // Strict decode: a truncated or corrupt PNG/JPEG is refused here, silently (libpng and libjpeg
  // print nothing), and only clean bytes reach OpenCV below.
  // PNG comes with its alpha from libpng; everything else is decoded as colour (EXIF orientation
  // applied), its alpha found below.
  const bool png = bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' && bytes[3] == 'G';
  const cv::Mat strict = decode_image_strict(bytes, path.string(), png);
  if (strict.channels() == 4) {
    // PNG (or another format) with alpha: no EXIF orientation to apply.
    cv::cvtColor(strict, out.bgr, cv::COLOR_BGRA2BGR);
    check_dimensions(path, out.bgr.cols, out.bgr.rows, " after decoding");
    std::vector<cv::Mat> ch;
    cv::split(strict, ch);
    double amin = 0.0;
    cv::minMaxLoc(ch[3], &amin);
    if (amin < 255.0) out.alpha = ch[3].clone();
    return out;
  }
  out.bgr = strict;
  check_dimensions(path, out.bgr.cols, out.bgr.rows, " after decoding");

  // Alpha only exists in the unchanged decode, which ignores the EXIF orientation. Find which of
  // the 8 orientations maps the unchanged colour onto the oriented one and apply it to alpha.
  if (hc == 2 || hc == 4 || hc == 0) {
    cv::Mat raw;
    try {
      raw = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
      raw.release();
    }
    if (!raw.empty() && (raw.channels() == 2 || raw.channels() == 4)) {
      raw = to_8bit(raw);
      std::vector<cv::Mat> ch;
      cv::split(raw, ch);
      cv::Mat alpha = ch.back();
      double amin = 0.0;
      cv::minMaxLoc(alpha, &amin);
      if (amin < 255.0) {
        cv::Mat colour;
        if (raw.channels() == 4) {
          cv::cvtColor(raw, colour, cv::COLOR_BGRA2BGR);
        } else {
          cv::cvtColor(ch[0], colour, cv::COLOR_GRAY2BGR);
        }
        int best = -1;
        double best_err = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 8; ++k) {
          cv::Mat c = orient(colour, k);
          if (c.size() != out.bgr.size()) continue;
          const double err = cv::norm(c, out.bgr, cv::NORM_L1);
          if (err < best_err) {
            best_err = err;
            best = k;
          }
          if (err == 0.0) break;
        }
        if (best >= 0) out.alpha = orient(alpha, best).clone();
      }
    }
  }
  return out;
}

}  // namespace gg
