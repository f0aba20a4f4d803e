#include "gg/deform/deform_config.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"

namespace gg {

const std::vector<std::string>& deform_weight_names() {
  static const std::vector<std::string> names = {"cd",   "cdrev", "lap", "triag", "jac",
                                                 "open", "repel", "2d",  "sil", "embed", "conf"};
  return names;
}

double DeformConfig::weight(const std::string& name) const {
  auto it = weights.find(name);
  return it == weights.end() ? 0.0 : it->second;
}

namespace {

void check_weight(const std::string& name, double value, const std::string& source) {
  const auto& names = deform_weight_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InvalidInputError(
        fmt::format("{}: unknown loss weight '{}' (known: {})", source, name, list));
  }
  if (!std::isfinite(value) || value < 0.0) {
    throw InvalidInputError(
        fmt::format("{}: weight '{}' must be a finite number >= 0, got {}", source, name, value));
  }
}

template <typename T>
void read_field(const nlohmann::json& j, const char* key, T& out, const std::string& source) {
  try {
    out = j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InvalidInputError(fmt::format("{}: '{}' has the wrong type", source, key));
  }
}

}  // namespace

DeformConfig deform_config_from_json(const nlohmann::json& j, const std::string& source,
                                     DeformConfig c) {
  if (!j.is_object()) throw InvalidInputError(fmt::format("{}: config must be a JSON object", source));
  for (const auto& [key, value] : j.items()) {
    if (key == "iterations") read_field(j, "iterations", c.iterations, source);
    else if (key == "learning_rate") read_field(j, "learning_rate", c.learning_rate, source);
    else if (key == "mesh_samples") read_field(j, "mesh_samples", c.mesh_samples, source);
    else if (key == "guide_samples") read_field(j, "guide_samples", c.guide_samples, source);
    else if (key == "seed") read_field(j, "seed", c.seed, source);
    else if (key == "cd_decay_start") read_field(j, "cd_decay_start", c.cd_decay_start, source);
    else if (key == "cd_decay_final") read_field(j, "cd_decay_final", c.cd_decay_final, source);
    else if (key == "protect_openings") read_field(j, "protect_openings", c.protect_openings, source);
    else if (key == "views") read_field(j, "views", c.views, source);
    else if (key == "view_size") read_field(j, "view_size", c.view_size, source);
    else if (key == "rollback_lr_factor") read_field(j, "rollback_lr_factor", c.rollback_lr_factor, source);
    else if (key == "max_rollbacks") read_field(j, "max_rollbacks", c.max_rollbacks, source);
    else if (key == "weights") {
      if (!value.is_object()) throw InvalidInputError(fmt::format("{}: 'weights' must be an object", source));
      for (const auto& [name, w] : value.items()) {
        if (!w.is_number()) throw InvalidInputError(fmt::format("{}: weight '{}' must be a number", source, name));
        check_weight(name, w.get<double>(), source);
        c.weights[name] = w.get<double>();
      }
    } else {
      throw InvalidInputError(fmt::format("{}: unknown config key '{}'", source, key));
    }
  }
  if (c.iterations < 0) throw InvalidInputError(fmt::format("{}: iterations must be >= 0", source));
  if (!(c.learning_rate > 0.0)) throw InvalidInputError(fmt::format("{}: learning_rate must be > 0", source));
  if (c.mesh_samples < 16 || c.guide_samples < 16)
    throw InvalidInputError(fmt::format("{}: sample counts must be >= 16", source));
  if (c.views < 1 || c.view_size < 16)
    throw InvalidInputError(fmt::format("{}: need views >= 1 and view_size >= 16", source));
  return c;
}

nlohmann::json to_json(const DeformConfig& c) {
  nlohmann::json j;
  j["iterations"] = c.iterations;
  j["learning_rate"] = c.learning_rate;
  j["mesh_samples"] = c.mesh_samples;
  j["guide_samples"] = c.guide_samples;
  j["seed"] = c.seed;
  j["weights"] = c.weights;
  j["cd_decay_start"] = c.cd_decay_start;
  j["cd_decay_final"] = c.cd_decay_final;
  j["protect_openings"] = c.protect_openings;
  j["views"] = c.views;
  j["view_size"] = c.view_size;
  j["rollback_lr_factor"] = c.rollback_lr_factor;
  j["max_rollbacks"] = c.max_rollbacks;
  return j;
}

DeformConfig load_deform_config(const std::filesystem::path& path, DeformConfig base) {
  const std::string text = read_text_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInputError(fmt::format("{}: not valid JSON ({})", path.string(), e.what()));
  }
  return deform_config_from_json(j, path.string(), std::move(base));
}

void set_weight(DeformConfig& c, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw InvalidInputError(
        fmt::format("--weight '{}': expected NAME=VALUE, e.g. cd=20", assignment));
  }
  const std::string name = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  double value = 0.0;
  try {
    std::size_t used = 0;
    value = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw InvalidInputError(fmt::format("--weight '{}': '{}' is not a number", assignment, text));
  }
  check_weight(name, value, "--weight");
  c.weights[name] = value;
}

}  // namespace gg
