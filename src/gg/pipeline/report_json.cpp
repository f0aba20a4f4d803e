#include "gg/pipeline/report_json.h"

#include <system_error>

namespace gg {

nlohmann::json report_header(const std::string& command, const std::string& units) {
  return {{"command", command}, {"version", GG_VERSION}, {"units", units}};
}

void put_path(nlohmann::json& report, const std::string& key, const std::filesystem::path& path) {
  report[key] = path.string();
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(path, ec);
  report[key + "_absolute"] = (ec ? path : abs.lexically_normal()).string();
}

}  // namespace gg
