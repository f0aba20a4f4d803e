// Conventions every JSON report follows (generate, deform, texture): snake_case keys, no dotted
// keys, `version` and `units` in each, files as given plus their absolute path.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace gg {

// {"command": command, "version": GG_VERSION, "units": units}.
nlohmann::json report_header(const std::string& command, const std::string& units = "m");

// report[key] = the path as given; report[key + "_absolute"] = its absolute, normalised form.
void put_path(nlohmann::json& report, const std::string& key, const std::filesystem::path& path);

}  // namespace gg
