#include "gg/pipeline/export_garment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/weld.h"
#include "gg/geometry/vertex_normals.h"
#include "gg/texture/texel_geometry.h"

namespace gg {
namespace {

Eigen::RowVector3d extent(const Eigen::Ref<const MatX3d>& V) {
  return V.colwise().maxCoeff() - V.colwise().minCoeff();
}

}  // namespace

MetricPlacement metric_placement(const Eigen::Ref<const MatX3d>& template_V, const UnitChoice& unit,
                                 const Eigen::Ref<const MatX3d>& guide_V,
                                 const Eigen::Ref<const MatX3d>& result_V, const MetricOptions& o) {
  if (o.garment_height_m < 0 || o.garment_width_m < 0) {
    throw InvalidInputError("--garment-height / --garment-width must be positive (metres)");
  }
  MetricPlacement p;
  const Eigen::RowVector3d r = extent(result_V);
  if (o.garment_height_m > 0) {
    p.scale = o.garment_height_m / std::max(r.y(), 1e-12);
    p.rule = fmt::format("--garment-height {} m", o.garment_height_m);
  } else if (o.garment_width_m > 0) {
    p.scale = o.garment_width_m / std::max(r.x(), 1e-12);
    p.rule = fmt::format("--garment-width {} m", o.garment_width_m);
  } else {
    const double template_m = extent(template_V).maxCoeff() * metres_per_unit(unit.unit);
    p.scale = template_m / std::max(extent(guide_V).maxCoeff(), 1e-12);
    p.rule = fmt::format("the template's longest side ({:.3f} m, template in {} {}) onto the guide's",
                         template_m, unit_name(unit.unit), unit.inferred ? "(inferred)" : "(given)");
  }
  const Eigen::RowVector3d lo = result_V.colwise().minCoeff(), hi = result_V.colwise().maxCoeff();
  p.origin = Eigen::RowVector3d(0.5 * (lo.x() + hi.x()), lo.y(), 0.5 * (lo.z() + hi.z()));
  return p;
}

MatX3d apply_placement(const MetricPlacement& p, const Eigen::Ref<const MatX3d>& V) {
  return (p.scale * (V.rowwise() - p.origin)).eval();
}

PixelFromXy placed_pixel_from_xy(const PixelFromXy& A, const MetricPlacement& p) {
  // x = x_m / s + o  =>  A (x, y, 1) = A.col(0) x_m / s + A.col(1) y_m / s + A (o_x, o_y, 1).
  PixelFromXy B;
  B.col(0) = A.col(0) / p.scale;
  B.col(1) = A.col(1) / p.scale;
  B.col(2) = A * Eigen::Vector3d(p.origin.x(), p.origin.y(), 1.0);
  return B;
}

ExportMesh prepare_export_mesh(const TriMesh& garment) {
  ExportMesh e;
  e.mesh = garment;
  const WeldResult w = weld_positions(garment.V, garment.F);
  e.mesh.N = vertex_normals(w.V, w.F);
  e.mesh.FN = w.F;
  e.welded_index = w.map;
  e.welded_vertices = int(w.V.rows());
  // Vertices that no face uses get no normal from their faces; give them +Z so every normal is
  // a unit vector (OBJ and glTF readers expect that).
  for (Eigen::Index i = 0; i < e.mesh.N.rows(); ++i)
    if (!(e.mesh.N.row(i).norm() > 0.5)) e.mesh.N.row(i) = Eigen::RowVector3d(0, 0, 1);
  return e;
}

nlohmann::json named_openings(const ExportMesh& e) {
  // The welded positions: the first original vertex of each welded one.
  MatX3d W(e.welded_vertices, 3);
  for (Eigen::Index i = e.mesh.V.rows() - 1; i >= 0; --i) W.row(e.welded_index(i)) = e.mesh.V.row(i);
  const std::vector<BoundaryLoop> loops = boundary_loops(W, e.mesh.FN);
  const Eigen::RowVector3d lo = W.colwise().minCoeff(), hi = W.colwise().maxCoeff();
  const double cx = 0.5 * (lo.x() + hi.x()), width = std::max(hi.x() - lo.x(), 1e-12);
  const double height = std::max(hi.y() - lo.y(), 1e-12);
  std::vector<std::string> names;
  std::map<std::string, int> count;
  nlohmann::json out = nlohmann::json::array();
  for (const BoundaryLoop& l : loops) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int v : l.vertices) c += W.row(v);
    c /= double(std::max<std::size_t>(l.vertices.size(), 1));
    const double t = (c.y() - lo.y()) / height;
    std::string name = t > 2.0 / 3.0 ? "top" : (t < 1.0 / 3.0 ? "bottom" : "middle");
    if (c.x() - cx > 0.15 * width) name += "_left";
    if (c.x() - cx < -0.15 * width) name += "_right";
    names.push_back(name);
    ++count[name];
    out.push_back({{"name", name}, {"vertices", l.vertices}, {"perimeter", l.perimeter},
                   {"area", l.area}, {"centre", {c.x(), c.y(), c.z()}}});
  }
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (count[names[i]] > 1) out[i]["name"] = fmt::format("{}_{}", names[i], ++seen[names[i]]);
  return out;
}

nlohmann::json texel_density(const TriMesh& m, int atlas_size) {
  double uv_area = 0.0, area = 0.0;
  // Per UV island (faces sharing UV vertices): the same ratio, for the spread of densities.
  Eigen::VectorXi island;
  int islands = 0;
  if (m.has_uvs()) {
    const Connectivity c = build_connectivity(m.FUV, int(m.UV.rows()));
    island = c.vertex_components.face_component;
    islands = c.vertex_components.count;
  }
  std::vector<double> island_area(islands, 0.0), island_uv_area(islands, 0.0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const double af = 0.5 * (b - a).cross(c - a).norm();
    area += af;
    if (m.has_uvs()) {
      const Eigen::Vector2d p = m.UV.row(m.FUV(f, 0)), q = m.UV.row(m.FUV(f, 1)), r = m.UV.row(m.FUV(f, 2));
      const double uf = 0.5 * std::abs((q - p).x() * (r - p).y() - (q - p).y() * (r - p).x());
      uv_area += uf;
      island_area[island(f)] += af;
      island_uv_area[island(f)] += uf;
    }
  }
  nlohmann::json j;
  j["texel_density_px_per_m"] = area > 0 ? double(atlas_size) * std::sqrt(uv_area / area) : 0.0;
  j["uv_coverage"] = uv_area;
  if (m.has_uvs()) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (int i = 0; i < islands; ++i) {
      if (!(island_area[i] > 0)) continue;
      const double d = double(atlas_size) * std::sqrt(island_uv_area[i] / island_area[i]);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    j["uv_islands"] = islands;
    if (hi > 0) j["texel_density_range_px_per_m"] = {lo, hi};
  }
  if (m.has_uvs()) {
    const Eigen::RowVector2d lo = m.UV.colwise().minCoeff(), hi = m.UV.colwise().maxCoeff();
    j["uv_bbox"] = {lo.x(), lo.y(), hi.x(), hi.y()};
  }
  return j;
}

}  // namespace gg
