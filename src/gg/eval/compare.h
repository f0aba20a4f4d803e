// `garmentgen compare`: how close a generated garment is to the real garment it should become,
// with the numbers of the deformation quality bar — opening areas, triangle health, front
// silhouette IoU and two-sided Chamfer distance, the latter also for the undeformed template and
// the guide as references. Every mesh is first normalised to the shared frame.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct CompareOptions {
  int samples = 20000;        // surface samples per mesh for the Chamfer distance
  int silhouette_size = 512;  // front silhouette resolution
  std::uint64_t seed = 7;
};

struct ChamferDistance {
  double mean = 0.0;     // 0.5 (mean_p d(p, B) + mean_q d(q, A)), distances (not squared)
  double squared = 0.0;  // mean_p d(p, B)^2 + mean_q d(q, A)^2
};

// Two-sided Chamfer distance between area-weighted surface samples of two meshes, in their own
// (common) frame.
ChamferDistance chamfer_distance(const MatX3d& VA, const MatX3i& FA, const MatX3d& VB,
                                 const MatX3i& FB, int samples, std::uint64_t seed);

// Mean silhouette IoU of two meshes (each normalised to the shared frame) over 24 views: 12
// azimuths (every 30 degrees) at elevations 0 and 30 degrees, perspective, size x size pixels.
double multiview_silhouette_iou(const MatX3d& VA, const MatX3i& FA, const MatX3d& VB,
                                const MatX3i& FB, int size = 256);

// The comparison report. `templ` (the undeformed template) and `guide` are optional references.
// Keys: iou, guide_multiview_iou (with a guide), chamfer {result, template, guide}, openings [{real_area, result_area, ratio, ...}],
// min_opening_ratio, angle_p01_deg, folded_edge_fraction, checks {name: bool}, pass.
nlohmann::json compare_garments(const TriMesh& result, const TriMesh& real,
                                const std::optional<TriMesh>& templ,
                                const std::optional<TriMesh>& guide, const CompareOptions& options = {});

// A few readable lines summarising compare_garments' report.
std::string format_compare(const nlohmann::json& report);

}  // namespace gg
