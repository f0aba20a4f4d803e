// Loading the garment picture for the generate stage: 8-bit BGR with the EXIF orientation applied,
// plus its alpha channel when the file has a meaningful one. Refuses files that are not images,
// tiny ones, and huge ones (checked from the header, before anything is decoded).
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace gg {

struct GarmentImage {
  cv::Mat bgr;    // 8-bit BGR, original resolution, EXIF orientation applied
  cv::Mat alpha;  // 8-bit alpha of the same size, or empty when the file has none or it is fully opaque
  std::filesystem::path path;
};

// Limits enforced by load_garment_image.
inline constexpr int kMinImageSide = 16;
inline constexpr double kMaxImagePixels = 100e6;

// Throws IoError (missing/unreadable) or InvalidInputError (not an image; smaller than 16 px on a
// side; larger than 100 megapixels, refused from the header without decoding), each message
// starting with the path.
GarmentImage load_garment_image(const std::filesystem::path& path);

}  // namespace gg
