// Image files in and out, with errors that name the file. Images are OpenCV matrices in OpenCV's
// channel order (BGR / BGRA, 8-bit).
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace gg {

// Reads an image as 8-bit BGR (3 channels), applying the EXIF orientation. Throws IoError when
// the file is missing or unreadable, InvalidInputError when it is not a decodable image.
cv::Mat read_image(const std::filesystem::path& path);

// Reads an image as 8-bit BGRA (4 channels), keeping its alpha channel (opaque when it has none).
// Uses cv::IMREAD_UNCHANGED, which does not apply the EXIF orientation. Errors as read_image.
cv::Mat read_image_rgba(const std::filesystem::path& path);

// 8-bit copy of an image of any depth (16-bit scaled by 1/257, float by 255).
cv::Mat to_8bit(const cv::Mat& img);

// Writes `image` (8- or 16-bit, 1, 3 or 4 channels) as PNG, atomically.
void write_png(const cv::Mat& image, const std::filesystem::path& path);

}  // namespace gg
