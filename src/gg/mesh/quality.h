// Triangle-quality measures of a mesh: angles, aspect, edge-length spread, area spread and folded
// edges (adjacent faces whose normals point against each other), the numbers that tell whether a
// deformation kept the template's triangles usable for simulation.
#pragma once

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Order statistics of a sample; percentiles are the nearest-rank-below value sorted[floor(q(n-1))].
struct StatSummary {
  double min = 0, p01 = 0, median = 0, mean = 0, max = 0;
};
StatSummary summarize(const Eigen::Ref<const Eigen::VectorXd>& x);

// The smallest interior angle of triangle f in degrees (0 for a degenerate triangle).
double triangle_min_angle(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          Eigen::Index f);

// #F smallest interior angle of each triangle in degrees (0 for degenerate triangles).
Eigen::VectorXd triangle_min_angles(const Eigen::Ref<const MatX3d>& V,
                                    const Eigen::Ref<const MatX3i>& F);

// #F aspect quality 12*sqrt(3)*area / perimeter^2 (1 for an equilateral triangle, 0 degenerate).
Eigen::VectorXd triangle_aspect(const Eigen::Ref<const MatX3d>& V,
                                const Eigen::Ref<const MatX3i>& F);

struct QualityReport {
  Eigen::VectorXd min_angle_deg;  // #F
  Eigen::VectorXd aspect;         // #F
  StatSummary min_angle;          // of min_angle_deg
  StatSummary aspect_stats;       // of aspect
  double edge_cv = 0;             // std / mean of the unique edge lengths
  // max / min face area over faces with positive area (degenerate faces are reported by the
  // topology analysis), and the p99 / p01 ratio which ignores a few outliers.
  double area_ratio = 0;
  double area_ratio_p99_p01 = 0;
  int interior_edges = 0;  // edges with exactly two faces
  int folded_edges = 0;    // interior edges whose face normals have a negative dot product
  double folded_edge_fraction = 0;  // folded_edges / interior_edges (0 when there are none)
};

// Quality of (V, F). Run it on welded positions so UV seams count as interior edges.
QualityReport analyze_quality(const Eigen::Ref<const MatX3d>& V,
                              const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
