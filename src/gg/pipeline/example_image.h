// Example garment pictures drawn by code, so the demo and the tests have a "product photo"
// without downloading one: a garment on a plain light background, with a print and soft shading.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace gg {

// kind: "tshirt" (short sleeves), "dress" (sleeveless, flared) or "longsleeve". 8-bit BGR,
// `height` pixels tall (width 0.8 × height). Throws InvalidInputError for an unknown kind.
cv::Mat make_example_photo(const std::string& kind, int height = 800);

}  // namespace gg
