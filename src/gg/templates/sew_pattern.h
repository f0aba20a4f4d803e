// Sewing a pattern into a template mesh: every panel meshed at one particle distance with equal
// vertex counts along stitched edge pairs, stitched vertices merged into one manifold mesh, the
// rest shape rounded out from the seams so front and back separate and sleeves and legs become
// tubes, and the panels' own coordinates packed into [0,1]^2 as the UV layout.
#pragma once

#include <string>
#include <vector>

#include "gg/mesh/tri_mesh.h"
#include "gg/templates/mesh_panel.h"
#include "gg/templates/pattern.h"
#include "gg/templates/relax_garment.h"

namespace gg::templates {

// How the panels are rounded apart from their seams (seams between panels whose outsides face
// different ways, e.g. front and back). A vertex at distance d (cm, in the flat placement) from
// the nearest such seam rolls over a quarter circle of radius `roll` (the surface leaves the seam
// at a right angle, so front and back meet smoothly), then rises along its panel's outside by up
// to `bulge` over the distance `spread`.
struct RestShapeOptions {
  double roll = 1.8;     // cm
  double bulge = 5.0;    // cm
  double spread = 15.0;  // cm
};

struct SewOptions {
  PanelMeshOptions mesh;  // particle distance (cm) and Lloyd passes
  RestShapeOptions rest;
  RelaxOptions relax;    // the rounded shape relaxed to the pattern's edge lengths (gg/sim)
  double uv_gap = 0.01;  // UV units between islands and around the border
};

struct SewnGarment {
  TriMesh mesh;  // metres, Y up, +Z front; face_group = panel index, group_names = panel names
  // #V: for each mesh vertex, the panels it belongs to (more than one on seams).
  std::vector<std::vector<int>> vertex_panels;
  double uv_scale = 0;  // UV units per cm, the same for every panel
};

// Meshes, stitches and shapes `pattern` (validated first; InvalidInputError names the panel and
// edge). The result is translated so that its bounding box is centred on the Y axis in x and z
// and its lowest point is at y = 0. Throws InvalidInputError for particle distances outside
// [0.5, 10] cm and TopologyError when the stitched mesh is not manifold.
SewnGarment sew_pattern(const Pattern& pattern, const SewOptions& options = {});

}  // namespace gg::templates
