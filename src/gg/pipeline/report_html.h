// The HTML report of `generate`: input image, mask, guide and result renders, loss curves and the
// mesh-quality numbers, on one self-contained page that refers to the files beside it.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace gg {

// The page for a report.json object (as written by generate).
std::string report_html(const nlohmann::json& report);

}  // namespace gg
