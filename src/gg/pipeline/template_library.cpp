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

namespace {

// The margin a garment must win by over a commoner one that explains the silhouette nearly as well
// (added to its distance): a plain T-shirt before a polo or a T-shirt dress, a tank before a slip
// dress, a long-sleeve shirt before an open jacket.
double kind_complexity(const std::string& name) {
  static const std::pair<const char*, double> costs[] = {{"polo-shirt", 0.05}, {"t-shirt-dress", 0.1}, {"sleeveless-dress", 0.05},
                                                         {"open-jacket", 0.05}, {"a-line-skirt", 0.05}, {"poncho", 0.1}};
  for (const auto& [n, c] : costs)
    if (name == n) return c;
  return 0.0;
}

}  // namespace

// A sleeved garment's front mask with both sleeves swung down by `deg` about the top of the body's
// sides, as a shirt is laid (or worn) with its arms hanging: the library's kimono sleeves stop at
// 44 degrees below horizontal, a photographed sleeve often hangs at 60-80. The body's half-width is
// taken at 90% of the height (a top's sides are straight there); everything outside it is sleeve.
cv::Mat lower_sleeves(const cv::Mat& front, double deg) {
  const int pad = front.rows / 2;
  cv::Mat m;
  cv::copyMakeBorder(front > 127, m, 0, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  const int y_body = 9 * front.rows / 10;
  const uchar* row = m.ptr<uchar>(y_body);
  int lo = 0, hi = m.cols - 1;
  while (lo < m.cols && !row[lo]) ++lo;
  while (hi > lo && !row[hi]) --hi;
  if (hi - lo < 4) return m;
  cv::Mat out = m.clone();
  for (const int side : {+1, -1}) {
    const int xp = side > 0 ? hi : lo;
    int yp = 0;
    while (yp < y_body && !m.at<uchar>(yp, xp)) ++yp;
    cv::Mat sleeve = cv::Mat::zeros(m.size(), CV_8U);
    const cv::Rect outside = side > 0 ? cv::Rect(xp + 1, 0, m.cols - xp - 1, m.rows) : cv::Rect(0, 0, xp, m.rows);
    m(outside).copyTo(sleeve(outside));
    out(outside).setTo(0);
    cv::Mat turned;
    cv::warpAffine(sleeve, turned, cv::getRotationMatrix2D(cv::Point2f(float(xp), float(yp)), -side * deg, 1.0), m.size(),
                   cv::INTER_NEAREST);
    out |= turned;
  }
  return out;
}

std::vector<TemplateMatch> rank_library_templates(const cv::Mat& mask) {
  const cv::Mat upright = upright_silhouette(mask);
  const SilhouetteFeatures target = silhouette_features(upright);
  const SilhouetteFeatures target_strapless = silhouette_features(without_thin_straps(upright));
  std::vector<TemplateMatch> ranking;
  constexpr double kAtLimit = 0.1, kPrior = 0.12, kTypical = 3.0, kTypicalTop = 1.0,
                   kTypicalFlare = 2.0;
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
        const templates::GarmentParameter* it = templates::find_parameter(kind, name);
        if (!it) continue;
        const double x = values.at(name);
        c += kPrior * std::abs(x - it->value) / (it->max - it->min);
        if (x <= it->min || x >= it->max) c += kAtLimit;
      }
      return c;
    };
    const bool strapped = templates::find_parameter(kind, "strap") != nullptr;
    const bool sleeved = templates::find_parameter(kind, "sleeve_length") != nullptr;
    const double kind_cost = kind_complexity(kind.name);
    const bool top = kind.kind == "top";
    // Typicality: a garment fitted shorter for its width than its kind at its defaults (a dress
    // at its shortest and widest has a top's shape) pays kTypical per unit of log length / chest
    // it is short by, a top only kTypicalTop (a cropped tank or T-shirt is still one, shorter than
    // the library's); one fitted with less flare than its kind's (a T-shirt dress with a straight
    // hem is a long T-shirt) kTypicalFlare per unit of hem / chest.
    const SilhouetteFeatures usual = silhouette_features(pattern_front_mask(kind.make(v)));
    const auto distance = [&](const templates::ParameterValues& values) {
      const cv::Mat front = pattern_front_mask(kind.make(values));
      const SilhouetteFeatures tf = silhouette_features(front);
      double d = feature_distance(target, tf);
      // Thin straps are often lost in a product photo's mask: compare the bodices without them too.
      if (strapped) d = std::min(d, feature_distance(target_strapless, silhouette_features(without_thin_straps(front))));
      // Long sleeves in the picture: also with the sleeves hanging lower.
      if (sleeved && target.sleeve_end >= 0.6)
        for (const double deg : {20.0, 40.0}) d = std::min(d, feature_distance(target, silhouette_features(lower_sleeves(front, deg))));
      const double typicality =
          (top ? kTypicalTop : kTypical) * std::max(0.0, usual.length_ratio - tf.length_ratio) +
          kTypicalFlare * std::max(0.0, usual.flare - tf.flare);
      return d + typicality + prior(values) + kind_cost;
    };
    double best = distance(v);
    for (int pass = 0; pass < 2; ++pass)
      for (const char* name : kFitted) {
        const templates::GarmentParameter* it = templates::find_parameter(kind, name);
        if (!it) continue;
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
