#include "gg/pipeline/template_library.h"

#include <algorithm>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/eval/silhouette.h"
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

double front_silhouette_match(const TriMesh& mesh, const cv::Mat& mask, int size) {
  // Both bounding boxes are stretched onto the same square (each axis on its own): proportions are
  // left to the deformation, what is compared is the shape (sleeves, legs, flare).
  const Eigen::RowVector2d lo = mesh.V.leftCols<2>().colwise().minCoeff();
  const Eigen::RowVector2d hi = mesh.V.leftCols<2>().colwise().maxCoeff();
  const Eigen::RowVector2d ext = (hi - lo).cwiseMax(1e-12);
  MatX3d U = mesh.V;
  U.col(0) = (mesh.V.col(0).array() - lo.x()) / ext.x();
  U.col(1) = (mesh.V.col(1).array() - lo.y()) / ext.y();
  const cv::Mat a = front_silhouette(U, mesh.F, SilhouetteWindow{0.0, 0.0, 1.0, size});
  const cv::Rect box = cv::boundingRect(mask > 127);
  if (box.area() == 0) throw InvalidInputError("template selection: the mask is empty");
  cv::Mat b;
  cv::resize(mask(box), b, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  return mask_iou(a, b > 127);
}

std::vector<std::pair<std::string, double>> rank_builtin_templates(const cv::Mat& mask) {
  std::vector<std::pair<std::string, double>> ranking;
  for (const std::string& name : builtin_template_names()) {
    ranking.emplace_back(name, front_silhouette_match(builtin_template(name), mask));
  }
  std::stable_sort(ranking.begin(), ranking.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return ranking;
}

}  // namespace gg
