#include "gg/pipeline/template_library.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/pipeline/silhouette_features.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/templates/garment_library.h"

namespace gg {

const std::vector<std::string>& builtin_template_names() {
  static const std::vector<std::string> names = {"tshirt", "tank-top", "dress", "skirt", "trousers"};
  return names;
}

TriMesh builtin_template(const std::string& name) {
  const GarmentShapeOptions o{.edge_length = 0.0188};
  if (name == "tshirt") return make_tshirt_mesh(o);
  if (name == "tank-top") return make_tank_top_mesh(o);
  if (name == "dress") return make_dress_mesh(o);
  if (name == "skirt") return make_skirt_mesh(o);
  if (name == "trousers") return make_trousers_mesh(o);
  if (const templates::GarmentKind* k = templates::find_garment(name)) return templates::make_garment(*k).mesh;
  std::string list;
  for (const auto& n : builtin_template_names()) list += (list.empty() ? "" : ", ") + n;
  for (const auto& k : templates::garment_library()) list += ", " + k.name;
  throw InvalidInputError(fmt::format("unknown template '{}' (built-in: {}; or a mesh file)", name, list));
}

bool is_builtin_template(const std::string& spec) {
  const auto& names = builtin_template_names();
  return std::find(names.begin(), names.end(), spec) != names.end() || templates::find_garment(spec) != nullptr;
}

TriMesh load_template(const std::string& spec) {
  if (is_builtin_template(spec)) return builtin_template(spec);
  return read_mesh(spec);
}

cv::Mat pattern_front_mask(const templates::Pattern& pattern, int height) {
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  Eigen::AlignedBox2d box;
  for (const templates::Panel& panel : pattern.panels) {
    const Eigen::Matrix3d R = panel.placement.rotation();
    std::vector<Eigen::Vector2d> pts;
    for (int e = 0; e < static_cast<int>(panel.edges.size()); ++e) {
      const auto line = templates::edge_polyline(panel, e, 16);
      for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        const Eigen::Vector3d q = R * Eigen::Vector3d(line[k].x(), line[k].y(), 0) + panel.placement.translation;
        pts.emplace_back(q.x(), q.y());
        box.extend(pts.back());
      }
    }
    outlines.push_back(std::move(pts));
  }
  const double s = (height - 1) / std::max(box.sizes().y(), 1e-9);
  cv::Mat mask = cv::Mat::zeros(height, std::max(1, int(std::ceil(box.sizes().x() * s)) + 1), CV_8U);
  for (const auto& pts : outlines) {
    std::vector<cv::Point> poly;
    for (const auto& p : pts)
      poly.emplace_back(int(std::lround((p.x() - box.min().x()) * s)), int(std::lround((box.max().y() - p.y()) * s)));
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  }
  return mask;
}

std::vector<TemplateMatch> rank_library_templates(const cv::Mat& mask) {
  const SilhouetteFeatures target = silhouette_features(upright_silhouette(mask));
  std::vector<TemplateMatch> ranking;
  constexpr double kAtLimit = 0.03, kPrior = 0.12;
  static const char* const kFitted[] = {"length", "sleeve_length", "chest", "hem", "width", "leg_opening", "sleeve_angle", "strap"};
  for (const templates::GarmentKind& kind : templates::garment_library()) {
    templates::ParameterValues v = templates::resolve_parameters(kind, {});
    // The simplest explanation first: a fit that needs measurements far from the garment's
    // defaults (a T-shirt dress at its shortest and widest for a T-shirt, a sleeveless dress for
    // a tank top) pays kPrior per full range of distance from them, and kAtLimit for each one at
    // an end of its range.
    const auto prior = [&](const templates::ParameterValues& values) {
      double c = 0;
      for (const char* name : kFitted) {
        const auto it = std::find_if(kind.parameters.begin(), kind.parameters.end(),
                                     [&](const templates::GarmentParameter& p) { return p.name == name; });
        if (it == kind.parameters.end()) continue;
        const double x = values.at(name);
        c += kPrior * std::abs(x - it->value) / (it->max - it->min);
        if (x <= it->min || x >= it->max) c += kAtLimit;
      }
      return c;
    };
    const auto distance = [&](const templates::ParameterValues& values) {
      return feature_distance(target, silhouette_features(pattern_front_mask(kind.make(values)))) + prior(values);
    };
    double best = distance(v);
    for (int pass = 0; pass < 2; ++pass)
      for (const char* name : kFitted) {
        const auto it = std::find_if(kind.parameters.begin(), kind.parameters.end(),
                                     [&](const templates::GarmentParameter& p) { return p.name == name; });
        if (it == kind.parameters.end()) continue;
        for (int k = 0; k <= 6; ++k) {
          templates::ParameterValues trial = v;
          trial[name] = it->min + (it->max - it->min) * k / 6.0;
          if (const double d = distance(trial); d < best) best = d, v = std::move(trial);
        }
      }
    ranking.push_back({kind.name, std::exp(-best), v});
  }
  std::stable_sort(ranking.begin(), ranking.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  return ranking;
}

}  // namespace gg
