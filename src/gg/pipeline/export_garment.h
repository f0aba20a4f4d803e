// Preparing a generated garment for other tools (Blender, three.js, cloth simulators): metres with a
// documented placement, smooth normals that stay continuous across UV seams, the welded vertex index
// and named openings that let a loader restore the simulation topology from a seam-split GLB.
#pragma once

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/mesh/units.h"
#include "gg/render/image_camera.h"

namespace gg {

// How a result in the guide's frame becomes metres: x_m = scale * (x - origin).
struct MetricPlacement {
  double scale = 1.0;                         // metres per guide unit
  Eigen::RowVector3d origin = Eigen::RowVector3d::Zero();  // guide-frame point that becomes (0, 0, 0)
  std::string rule;                           // how the scale was chosen, for the report
};

struct MetricOptions {
  double garment_height_m = 0.0;  // > 0: the result's height (y extent) in metres
  double garment_width_m = 0.0;   // > 0: the result's width (x extent) in metres (height wins)
};

// The placement convention of every generated garment: Y up, front +Z, the origin on the
// garment's vertical axis at its lowest point (bounding-box centre in x and z, minimum y), so the
// garment stands on the floor plane y = 0. The scale makes the template's longest side its real
// length (the deformation maps the template's longest side onto the guide's), unless a height or
// width is given. `template_V` is in the template file's units, `result_V` and `guide_V` in the
// guide's frame. Throws InvalidInputError for a bad unit name or a non-positive size.
MetricPlacement metric_placement(const Eigen::Ref<const MatX3d>& template_V, const UnitChoice& template_unit,
                                 const Eigen::Ref<const MatX3d>& guide_V,
                                 const Eigen::Ref<const MatX3d>& result_V, const MetricOptions& options);

// The placement convention in words (reports, GLB extras).
inline constexpr const char* kPlacementConvention =
    "metres, Y up, front +Z, origin on the vertical axis at the garment's lowest point (bounding-box "
    "centre in x and z, minimum y = 0)";

// scale * (V - origin), row by row.
MatX3d apply_placement(const MetricPlacement& p, const Eigen::Ref<const MatX3d>& V);

// The image camera of the placed result: A' (x_m, y_m, 1) = A (x, y, 1) for x_m = scale (x - origin).
PixelFromXy placed_pixel_from_xy(const PixelFromXy& A, const MetricPlacement& p);

// The mesh ready for export: N / FN set to smooth area-weighted normals computed on the welded
// positions (so both sides of a UV seam, and of a position seam, get the same normal), and
// `welded_index` (#V) mapping each vertex to its welded vertex (the GLB's _GARMENT_VERTEX).
struct ExportMesh {
  TriMesh mesh;
  Eigen::VectorXi welded_index;
  int welded_vertices = 0;
};
ExportMesh prepare_export_mesh(const TriMesh& garment);

// The openings (boundary loops of the welded mesh) with names from their place on the garment
// (Y up, front +Z): "top", "bottom" or "middle" by the loop centre's height (upper, lower or middle
// third), then "_left" / "_right" when it is off the vertical axis by more than 15% of the width
// (the wearer's left is +x), numbered when two share a name. Each entry: name, welded vertex
// indices in loop order, perimeter and area (in the mesh's units), centre.
nlohmann::json named_openings(const ExportMesh& mesh);

// Texel density of a textured mesh with an atlas of `atlas_size` texels: {texel_density_px_per_m
// (sqrt of UV area in texels over surface area), uv_coverage (UV area / atlas area, overlaps
// counted twice), uv_bbox [u0, v0, u1, v1], uv_islands (faces connected through UV vertices),
// texel_density_range_px_per_m [lowest, highest] of the islands' own densities}.
nlohmann::json texel_density(const TriMesh& mesh, int atlas_size);

}  // namespace gg
