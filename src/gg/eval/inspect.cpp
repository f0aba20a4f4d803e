#include "gg/eval/inspect.h"

#include <algorithm>

#include <fmt/core.h>

#include "gg/geometry/self_intersections.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"
#include "gg/mesh/weld.h"

namespace gg {

nlohmann::json inspect_mesh(const TriMesh& mesh) {
  validate(mesh, "inspect");
  nlohmann::json j;
  j["vertices"] = mesh.num_vertices();
  j["faces"] = mesh.num_faces();
  j["uvs"] = mesh.has_uvs() ? static_cast<int>(mesh.UV.rows()) : 0;

  const TopologyReport raw = analyze_topology(mesh.V, mesh.F);
  const WeldResult w = weld_positions(mesh.V, mesh.F, 1e-7);
  const TopologyReport t = analyze_topology(w.V, w.F);
  j["welded"] = w.num_merged;
  j["components"] = t.components.count;

  std::vector<const BoundaryLoop*> loops;
  for (const auto& l : t.boundary_loops) loops.push_back(&l);
  std::stable_sort(loops.begin(), loops.end(), [](const BoundaryLoop* a, const BoundaryLoop* b) {
    return a->perimeter > b->perimeter;
  });
  nlohmann::json jl = nlohmann::json::array();
  for (const BoundaryLoop* l : loops) {
    jl.push_back({{"vertices", l->vertices.size()}, {"perimeter", l->perimeter}, {"area", l->area}});
  }
  j["boundary_loops"] = {{"count", loops.size()}, {"loops", jl}};
  j["boundary_edges"] = t.boundary_edges.size();
  j["nonmanifold_edges"] = t.nonmanifold_edges.size();
  j["inconsistent_edges"] = t.inconsistent_edges.size();
  j["nonmanifold_vertices"] = t.nonmanifold_vertices.size();
  j["duplicate_vertices"] = raw.duplicate_vertices.size();
  j["unreferenced_vertices"] = raw.unreferenced_vertices.size();
  j["degenerate_faces"] = raw.degenerate_faces.size();
  j["self_intersections"] = count_self_intersections(w.V, w.F);
  j["euler_characteristic"] = t.euler_characteristic;

  const QualityReport q = analyze_quality(w.V, w.F);
  j["min_angle_deg"] = q.min_angle.min;
  j["angle_p01_deg"] = q.min_angle.p01;
  j["angle_median_deg"] = q.min_angle.median;
  j["angle_mean_deg"] = q.min_angle.mean;
  j["aspect_min"] = q.aspect_stats.min;
  j["aspect_p01"] = q.aspect_stats.p01;
  j["aspect_median"] = q.aspect_stats.median;
  j["edge_cv"] = q.edge_cv;
  j["area_ratio"] = q.area_ratio;
  j["area_ratio_p99_p01"] = q.area_ratio_p99_p01;
  j["folded_edges"] = q.folded_edges;
  j["folded_edge_fraction"] = q.folded_edge_fraction;

  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  j["bbox"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
  return j;
}

std::string format_inspect(const nlohmann::json& r) {
  std::string s;
  auto line = [&](const std::string& k, const std::string& v) { s += fmt::format("{:<22}{}\n", k, v); };
  auto num = [](const nlohmann::json& v) { return fmt::format("{:.4g}", v.get<double>()); };
  line("vertices", fmt::format("{} ({} merged by welding)", r["vertices"].get<int>(),
                               r["welded"].get<int>()));
  line("faces", std::to_string(r["faces"].get<int>()));
  line("uvs", std::to_string(r["uvs"].get<int>()));
  line("components", std::to_string(r["components"].get<int>()));
  line("euler characteristic", std::to_string(r["euler_characteristic"].get<int>()));
  line("openings", std::to_string(r["boundary_loops"]["count"].get<int>()));
  int i = 0;
  for (const auto& l : r["boundary_loops"]["loops"]) {
    line(fmt::format("  loop {}", i++),
         fmt::format("{} vertices, perimeter {}, area {}", l["vertices"].get<int>(),
                     num(l["perimeter"]), num(l["area"])));
  }
  line("non-manifold edges", std::to_string(r["nonmanifold_edges"].get<int>()));
  line("inconsistent edges", std::to_string(r["inconsistent_edges"].get<int>()));
  line("non-manifold vertices", std::to_string(r["nonmanifold_vertices"].get<int>()));
  line("duplicate vertices", std::to_string(r["duplicate_vertices"].get<int>()));
  line("unreferenced vertices", std::to_string(r["unreferenced_vertices"].get<int>()));
  line("degenerate faces", std::to_string(r["degenerate_faces"].get<int>()));
  line("self-intersections", std::to_string(r["self_intersections"].get<int>()));
  line("min angle (deg)", fmt::format("min {}, p01 {}, median {}", num(r["min_angle_deg"]),
                                      num(r["angle_p01_deg"]), num(r["angle_median_deg"])));
  line("aspect", fmt::format("min {}, p01 {}", num(r["aspect_min"]), num(r["aspect_p01"])));
  line("edge length cv", num(r["edge_cv"]));
  line("area ratio", fmt::format("max/min {}, p99/p01 {}", num(r["area_ratio"]),
                                 num(r["area_ratio_p99_p01"])));
  line("folded edges", fmt::format("{} ({:.3f}%)", r["folded_edges"].get<int>(),
                                   100.0 * r["folded_edge_fraction"].get<double>()));
  const auto& b = r["bbox"];
  line("bbox", fmt::format("[{}, {}, {}] .. [{}, {}, {}]", num(b["min"][0]), num(b["min"][1]),
                           num(b["min"][2]), num(b["max"][0]), num(b["max"][1]), num(b["max"][2])));
  return s;
}

}  // namespace gg
