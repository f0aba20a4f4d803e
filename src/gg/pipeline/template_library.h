// The built-in template library (procedural sewing-panel garments) and automatic template
// selection: each template's front silhouette, in the shared frame, against the garment mask.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Names of the built-in templates: tshirt, tank-top, dress, skirt, trousers.
const std::vector<std::string>& builtin_template_names();

// Whether `spec` names a built-in template: one of the names above or a garment of the sewn
// library (gg/templates/garment_library.h: t-shirt, open-jacket, pants, ...).
bool is_builtin_template(const std::string& spec);

// The built-in template `name` (about 5K faces), in metres with its real-world size (Y up, front
// +Z): tshirt 0.7 m tall, tank-top, dress, skirt 0.6 m, trousers 1.0 m (gg/mesh/garment_shapes.h
// gives each), or a library garment at its default measurements sewn at a 2 cm particle distance.
// Throws InvalidInputError for an unknown name.
TriMesh builtin_template(const std::string& name);

// A built-in template by name, or else the mesh file at `spec`.
TriMesh load_template(const std::string& spec);

// IoU between a mesh's front silhouette and a mask, each stretched so that its bounding box fills
// the same square (x and y scaled separately: shape, not proportions, decides).
double front_silhouette_match(const TriMesh& mesh, const cv::Mat& mask, int size = 128);

// Every built-in template ranked by front_silhouette_match, best first.
std::vector<std::pair<std::string, double>> rank_builtin_templates(const cv::Mat& mask);

}  // namespace gg
