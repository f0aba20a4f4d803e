#include "gg/deform/deform_config.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <type_traits>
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
  // A non-zero 'embed' needs an image-encoder model (--embed-model): deform_to_guide refuses
  // the weight when no term reads it, rather than ignoring it.
}

// Reads j[key] into `out` only if it is a value of exactly that type: an integer field takes an
// integral number that fits (2.0 is fine, 2.5 is not), a seed takes 0..2^64-1, a number must be
// finite, a flag must be true or false. Nothing is converted silently.
template <typename T>
void read_field(const nlohmann::json& j, const char* key, T& out, const std::string& source) {
  const nlohmann::json& v = j.at(key);
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw InvalidInputError(fmt::format("{}: '{}' must be true or false", source, key));
    out = v.get<bool>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      throw InvalidInputError(fmt::format("{}: '{}' must be a finite number", source, key));
    }
    out = v.get<T>();
  } else {
    static_assert(std::is_integral_v<T>);
    const auto bad = [&] {
      return InvalidInputError(fmt::format("{}: '{}' must be an integer in {}..{}, got {}", source, key,
                                           std::numeric_limits<T>::min(), std::numeric_limits<T>::max(),
                                           v.dump()));
    };
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) throw bad();
      out = static_cast<T>(u);
    } else if (v.is_number_integer()) {
      const auto i = v.get<std::int64_t>();
      if (i < 0 && std::is_unsigned_v<T>) throw bad();
      if (!std::is_unsigned_v<T> && (i < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                                     i > static_cast<std::int64_t>(std::numeric_limits<T>::max())))
        throw bad();
      out = static_cast<T>(i);
    } else if (v.is_number_float()) {
      // Integral floats are exact up to 2^53; beyond that they are no longer one integer.
      const double d = v.get<double>();
      if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9007199254740992.0 ||
          d < double(std::numeric_limits<T>::min()) || d > double(std::numeric_limits<T>::max()))
        throw bad();
      out = static_cast<T>(d);
    } else {
      throw bad();
    }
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
    else if (key == "final_weights") {
      if (!value.is_object()) throw InvalidInputError(fmt::format("{}: 'final_weights' must be an object", source));
      for (const auto& [name, f] : value.items()) {
        if (!f.is_number() || !std::isfinite(f.get<double>()) || f.get<double>() < 0.0)
          throw InvalidInputError(fmt::format("{}: final_weights '{}' must be a number >= 0", source, name));
        check_weight(name, 1.0, source);
        if (name == "cd" || name == "cdrev")
          throw InvalidInputError(fmt::format("{}: final_weights: the Chamfer weights' final factor is cd_decay_final", source));
        c.final_weights[name] = f.get<double>();
      }
    }
    else if (key == "embed_every") read_field(j, "embed_every", c.embed_every, source);
    else if (key == "conf_rest_every") read_field(j, "conf_rest_every", c.conf_rest_every, source);
    else if (key == "guide_resample_every") read_field(j, "guide_resample_every", c.guide_resample_every, source);
    else if (key == "mesh_resample_every") read_field(j, "mesh_resample_every", c.mesh_resample_every, source);
    else if (key == "coarse_view_size") read_field(j, "coarse_view_size", c.coarse_view_size, source);
    else if (key == "polish_min_angle") read_field(j, "polish_min_angle", c.polish_min_angle, source);
    else if (key == "polish_max_angle") read_field(j, "polish_max_angle", c.polish_max_angle, source);
    else if (key == "coarse_views") read_field(j, "coarse_views", c.coarse_views, source);
    else if (key == "coarse_mesh_faces") read_field(j, "coarse_mesh_faces", c.coarse_mesh_faces, source);
    else if (key == "fine_iterations") read_field(j, "fine_iterations", c.fine_iterations, source);
    else if (key == "fine_learning_rate") read_field(j, "fine_learning_rate", c.fine_learning_rate, source);
    else if (key == "average_iterations") read_field(j, "average_iterations", c.average_iterations, source);
    else if (key == "coarse_samples") read_field(j, "coarse_samples", c.coarse_samples, source);
    else if (key == "stop_window") read_field(j, "stop_window", c.stop_window, source);
    else if (key == "stop_rel_change") read_field(j, "stop_rel_change", c.stop_rel_change, source);
    else if (key == "stop_iou_change") read_field(j, "stop_iou_change", c.stop_iou_change, source);
    else if (key == "stop_min_iterations") read_field(j, "stop_min_iterations", c.stop_min_iterations, source);
    else if (key == "cd_decay_length") read_field(j, "cd_decay_length", c.cd_decay_length, source);
    else if (key == "protect_openings") read_field(j, "protect_openings", c.protect_openings, source);
    else if (key == "views") read_field(j, "views", c.views, source);
    else if (key == "view_size") read_field(j, "view_size", c.view_size, source);
    else if (key == "rollback_lr_factor") read_field(j, "rollback_lr_factor", c.rollback_lr_factor, source);
    else if (key == "max_rollbacks") read_field(j, "max_rollbacks", c.max_rollbacks, source);
    else if (key == "weights") {
      if (!value.is_object()) throw InvalidInputError(fmt::format("{}: 'weights' must be an object", source));
      for (const auto& [name, w] : value.items()) {
        if (!w.is_number() || !std::isfinite(w.get<double>()))
          throw InvalidInputError(fmt::format("{}: weight '{}' must be a number", source, name));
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
  if (c.cd_decay_start < 0 || !(c.cd_decay_final >= 0.0))
    throw InvalidInputError(fmt::format("{}: need cd_decay_start >= 0 and cd_decay_final >= 0", source));
  if (c.embed_every < 1) throw InvalidInputError(fmt::format("{}: embed_every must be >= 1", source));
  if (c.conf_rest_every < 0)
    throw InvalidInputError(fmt::format("{}: conf_rest_every must be >= 0", source));
  if (!(c.polish_min_angle >= 0.0 && c.polish_min_angle < 60.0))
    throw InvalidInputError(fmt::format("{}: polish_min_angle must be in [0, 60) degrees", source));
  if (!(c.polish_max_angle >= 0.0 && c.polish_max_angle < 60.0))
    throw InvalidInputError(fmt::format("{}: polish_max_angle must be in [0, 60) degrees", source));
  if (c.coarse_mesh_faces != 0 && c.coarse_mesh_faces < 100)
    throw InvalidInputError(fmt::format("{}: coarse_mesh_faces must be 0 (off) or at least 100", source));
  if (c.average_iterations < 0)
    throw InvalidInputError(fmt::format("{}: average_iterations must be >= 0 (0: the last iterate)", source));
  if (c.fine_iterations < 1) throw InvalidInputError(fmt::format("{}: fine_iterations must be at least 1", source));
  if (!(c.fine_learning_rate > 0.0 && std::isfinite(c.fine_learning_rate)))
    throw InvalidInputError(fmt::format("{}: fine_learning_rate must be positive", source));
  if (c.coarse_views < 0 || (c.coarse_samples != 0 && c.coarse_samples < 16))
    throw InvalidInputError(fmt::format("{}: need coarse_views >= 0 and coarse_samples 0 or >= 16", source));
  if (c.guide_resample_every < -1 || c.mesh_resample_every < 1 ||
      (c.coarse_view_size != 0 && c.coarse_view_size < 16))
    throw InvalidInputError(fmt::format(
        "{}: need guide_resample_every >= -1 (-1: by template size), mesh_resample_every >= 1 and coarse_view_size 0 or >= 16", source));
  if (c.stop_window < 0 || c.stop_min_iterations < 0 || c.cd_decay_length < 0 ||
      !(c.stop_rel_change >= 0.0) || !(c.stop_iou_change >= 0.0))
    throw InvalidInputError(fmt::format(
        "{}: need stop_window, stop_min_iterations, cd_decay_length, stop_rel_change and stop_iou_change >= 0",
        source));
  if (!(c.rollback_lr_factor > 0.0 && c.rollback_lr_factor < 1.0) || c.max_rollbacks < 0)
    throw InvalidInputError(fmt::format("{}: need 0 < rollback_lr_factor < 1 and max_rollbacks >= 0", source));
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
  j["final_weights"] = nlohmann::json::object();
  for (const auto& [name, f] : c.final_weights) j["final_weights"][name] = f;
  j["conf_rest_every"] = c.conf_rest_every;
  j["embed_every"] = c.embed_every;
  j["guide_resample_every"] = c.guide_resample_every;
  j["mesh_resample_every"] = c.mesh_resample_every;
  j["coarse_view_size"] = c.coarse_view_size;
  j["coarse_views"] = c.coarse_views;
  j["coarse_mesh_faces"] = c.coarse_mesh_faces;
  j["fine_iterations"] = c.fine_iterations;
  j["fine_learning_rate"] = c.fine_learning_rate;
  j["average_iterations"] = c.average_iterations;
  j["polish_min_angle"] = c.polish_min_angle;
  j["polish_max_angle"] = c.polish_max_angle;
  j["coarse_samples"] = c.coarse_samples;
  j["stop_window"] = c.stop_window;
  j["stop_rel_change"] = c.stop_rel_change;
  j["stop_iou_change"] = c.stop_iou_change;
  j["stop_min_iterations"] = c.stop_min_iterations;
  j["cd_decay_length"] = c.cd_decay_length;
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
  // nlohmann keeps the last of duplicate keys silently; a config that says two things is refused.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    if (event == nlohmann::json::parse_event_t::object_start) keys.emplace_back();
    else if (event == nlohmann::json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    else if (event == nlohmann::json::parse_event_t::key && !keys.empty() &&
             !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
      duplicate = parsed.get<std::string>();
    return true;
  };
  try {
    j = nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::parse_error& e) {
    std::string why = e.what();
    const auto at = why.find("parse error");
    throw InvalidInputError(fmt::format("{}: not valid JSON ({})", path.string(),
                                        at == std::string::npos ? why : why.substr(at)));
  }
  if (!duplicate.empty()) {
    throw InvalidInputError(fmt::format("{}: key '{}' appears twice", path.string(), duplicate));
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
