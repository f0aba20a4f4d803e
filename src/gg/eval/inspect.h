// The `garmentgen inspect` summary of a mesh: sizes, topology (on welded positions), openings with
// their perimeter and area, defects, self-intersections and triangle quality, as JSON and as text.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Keys: vertices, faces, uvs, welded (vertices merged by welding at 1e-7 of the bbox diagonal),
// components, boundary_loops {count, loops: [{vertices, perimeter, area}]} (largest perimeter
// first), boundary_edges, nonmanifold_edges, inconsistent_edges, nonmanifold_vertices,
// duplicate_vertices, unreferenced_vertices, degenerate_faces, self_intersections,
// euler_characteristic, min_angle_deg, angle_p01_deg, angle_median_deg, angle_mean_deg, aspect_min,
// aspect_p01, aspect_median, edge_cv, area_ratio, area_ratio_p99_p01, folded_edges,
// folded_edge_fraction, bbox {min, max}. Duplicates, unreferenced vertices and degenerate faces
// are counted on the mesh as stored; everything topological on the welded positions.
nlohmann::json inspect_mesh(const TriMesh& mesh);

// A few aligned lines of text for people, from the JSON above.
std::string format_inspect(const nlohmann::json& report);

}  // namespace gg
