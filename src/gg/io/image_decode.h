// Strict, silent image decoding. OpenCV decodes a truncated JPEG or PNG into an image with a gray
// or black remainder and lets libjpeg/libpng print their own messages on stderr; here PNG is
// decoded by libpng's simplified API (every error reported, nothing printed) and JPEG is first
// decoded once by libjpeg with its messages captured, so corrupt files are refused with one error.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace gg {

// Decodes PNG, JPEG or any other format OpenCV reads. Returns 8-bit BGR (3 channels) with the
// EXIF orientation applied, or with keep_alpha the image as stored (cv::IMREAD_UNCHANGED: no
// EXIF orientation) as BGRA when it has an alpha channel (still BGR when it has none). Throws InvalidInputError "<source>: corrupt PNG (...)" / "corrupt JPEG (...)" /
// "not a readable image" for bytes that do not decode completely and cleanly.
cv::Mat decode_image_strict(const std::vector<unsigned char>& bytes, const std::string& source,
                            bool keep_alpha);

}  // namespace gg
