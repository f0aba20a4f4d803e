#include "gg/eval/compare.h"

#include <algorithm>
#include <limits>

#include <fmt/core.h>

#include "gg/core/rng.h"
#include "gg/geometry/align.h"
#include "gg/eval/silhouette.h"
#include "gg/geometry/nearest_points.h"
#include "gg/geometry/sample_surface.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/weld.h"
#include "gg/render/camera.h"
#include "gg/render/mesh_renderer.h"

namespace gg {
namespace {

// Quality-bar thresholds (issue text of the deformation stage).
constexpr double kMinOpeningRatio = 0.3;
constexpr double kMinAngleP01 = 15.0;
constexpr double kMaxFoldedFraction = 0.005;
constexpr double kMinIou = 0.88;

struct Normalised {
  MatX3d V;  // welded positions in the shared frame
  MatX3i F;
};

Normalised normalise(const TriMesh& m) {
  WeldResult w = weld_positions(m.V, m.F, 1e-7);
  return {unit_box_frame(w.V).to_frame(w.V), std::move(w.F)};
}

Eigen::RowVector3d centroid(const MatX3d& V, const std::vector<int>& loop) {
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
  for (int v : loop) c += V.row(v);
  return c / double(std::max<std::size_t>(1, loop.size()));
}

}  // namespace

double multiview_silhouette_iou(const MatX3d& VA, const MatX3i& FA, const MatX3d& VB,
                                const MatX3i& FB, int size) {
  const MatX3d A = unit_box_frame(VA).to_frame(VA), B = unit_box_frame(VB).to_frame(VB);
  double sum = 0.0;
  int n = 0;
  for (double elevation : {0.0, 30.0}) {
    for (int k = 0; k < 12; ++k) {
      const Camera cam = orbit_camera(30.0 * k, elevation, 4.0, 40.0, size, size);
      sum += mask_iou(coverage_mask(A, FA, cam), coverage_mask(B, FB, cam));
      ++n;
    }
  }
  return sum / n;
}

ChamferDistance chamfer_distance(const MatX3d& VA, const MatX3i& FA, const MatX3d& VB,
                                 const MatX3i& FB, int samples, std::uint64_t seed) {
  Rng rng(seed);
  const SurfaceSamples a = sample_surface(VA, FA, samples, rng);
  const SurfaceSamples b = sample_surface(VB, FB, samples, rng);
  const Eigen::VectorXd dab = NearestPoints(b.points).squared_distances(a.points);
  const Eigen::VectorXd dba = NearestPoints(a.points).squared_distances(b.points);
  ChamferDistance c;
  c.mean = 0.5 * (dab.cwiseSqrt().mean() + dba.cwiseSqrt().mean());
  c.squared = dab.mean() + dba.mean();
  return c;
}

nlohmann::json compare_garments(const TriMesh& result, const TriMesh& real,
                                const std::optional<TriMesh>& templ,
                                const std::optional<TriMesh>& guide, const CompareOptions& o) {
  const Normalised R = normalise(result), T = normalise(real);
  nlohmann::json j;

  const SilhouetteWindow win = window_around(R.V, T.V, o.silhouette_size);
  j["iou"] = mask_iou(front_silhouette(R.V, R.F, win), front_silhouette(T.V, T.F, win));

  auto cd_json = [](const ChamferDistance& c) {
    return nlohmann::json{{"mean", c.mean}, {"squared", c.squared}};
  };
  const ChamferDistance cd_result = chamfer_distance(R.V, R.F, T.V, T.F, o.samples, o.seed);
  j["chamfer"]["result"] = cd_json(cd_result);
  double cd_bound = std::numeric_limits<double>::infinity();
  if (templ) {
    const Normalised P = normalise(*templ);
    const ChamferDistance c = chamfer_distance(P.V, P.F, T.V, T.F, o.samples, o.seed);
    j["chamfer"]["template"] = cd_json(c);
    cd_bound = std::min(cd_bound, 0.25 * c.mean);
  }
  if (guide) {
    const Normalised Gd = normalise(*guide);
    const ChamferDistance c = chamfer_distance(Gd.V, Gd.F, T.V, T.F, o.samples, o.seed);
    j["chamfer"]["guide"] = cd_json(c);
    cd_bound = std::min(cd_bound, 4.0 * c.mean);
    j["guide_multiview_iou"] = multiview_silhouette_iou(R.V, R.F, Gd.V, Gd.F);
  }

  // Openings: every opening of the real garment is matched to the result opening whose centroid
  // is nearest; the ratio of their areas is what shows a pinched opening.
  const std::vector<BoundaryLoop> rl = boundary_loops(R.V, R.F), tl = boundary_loops(T.V, T.F);
  j["openings"] = nlohmann::json::array();
  double min_ratio = tl.empty() ? 1.0 : std::numeric_limits<double>::infinity();
  for (const BoundaryLoop& t : tl) {
    const Eigen::RowVector3d ct = centroid(T.V, t.vertices);
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < rl.size(); ++k) {
      const double d = (centroid(R.V, rl[k].vertices) - ct).norm();
      if (d < best_d) best_d = d, best = int(k);
    }
    nlohmann::json e{{"real_area", t.area}, {"real_perimeter", t.perimeter},
                     {"centre", {ct.x(), ct.y(), ct.z()}}};
    double ratio = 0.0;
    if (best >= 0) {
      ratio = t.area > 0 ? rl[best].area / t.area : 0.0;
      e["result_area"] = rl[best].area;
      e["result_perimeter"] = rl[best].perimeter;
      e["centre_distance"] = best_d;
    }
    e["ratio"] = ratio;
    min_ratio = std::min(min_ratio, ratio);
    j["openings"].push_back(e);
  }
  j["result_openings"] = rl.size();
  j["real_openings"] = tl.size();
  j["min_opening_ratio"] = min_ratio;

  const QualityReport q = analyze_quality(R.V, R.F);
  j["angle_p01_deg"] = q.min_angle.p01;
  j["min_angle_deg"] = q.min_angle.min;
  j["folded_edge_fraction"] = q.folded_edge_fraction;

  nlohmann::json checks;
  checks["openings_area_ge_0.3"] = min_ratio >= kMinOpeningRatio;
  checks["angle_p01_ge_15"] = q.min_angle.p01 >= kMinAngleP01;
  checks["folded_le_0.5pct"] = q.folded_edge_fraction <= kMaxFoldedFraction;
  checks["iou_ge_0.88"] = j["iou"].get<double>() >= kMinIou;
  if (std::isfinite(cd_bound)) {
    j["chamfer"]["bound"] = cd_bound;
    checks["chamfer_within_bound"] = cd_result.mean <= cd_bound;
  }
  bool pass = true;
  for (const auto& [k, v] : checks.items()) pass = pass && v.get<bool>();
  j["checks"] = checks;
  j["pass"] = pass;
  return j;
}

std::string format_compare(const nlohmann::json& r) {
  std::string s;
  s += fmt::format("front silhouette IoU   {:.3f}\n", r["iou"].get<double>());
  s += fmt::format("chamfer (mean dist)    result {:.4f}", r["chamfer"]["result"]["mean"].get<double>());
  if (r["chamfer"].contains("template"))
    s += fmt::format("  template {:.4f}", r["chamfer"]["template"]["mean"].get<double>());
  if (r["chamfer"].contains("guide"))
    s += fmt::format("  guide {:.4f}", r["chamfer"]["guide"]["mean"].get<double>());
  s += "\n";
  if (r.contains("guide_multiview_iou"))
    s += fmt::format("silhouette IoU vs guide, 24 views  {:.3f}\n", r["guide_multiview_iou"].get<double>());
  s += fmt::format("openings               real {}  result {}  min area ratio {:.3f}\n",
                   r["real_openings"].get<int>(), r["result_openings"].get<int>(),
                   r["min_opening_ratio"].get<double>());
  s += fmt::format("triangles              p01 min angle {:.1f} deg  folded {:.3f}%\n",
                   r["angle_p01_deg"].get<double>(), 100.0 * r["folded_edge_fraction"].get<double>());
  for (const auto& [k, v] : r["checks"].items()) s += fmt::format("  [{}] {}\n", v.get<bool>() ? "ok" : "FAIL", k);
  s += r["pass"].get<bool>() ? "PASS\n" : "FAIL\n";
  return s;
}

}  // namespace gg
