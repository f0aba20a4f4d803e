// The built-in template library (procedural sewing-panel garments) and automatic template
// selection: shape features of each library garment's projected front silhouette against the
// garment mask's.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/templates/garment_library.h"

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

// The front silhouette of a sewing pattern: every panel's outline placed in 3D (its placement) and
// projected along -Z, drawn `height` pixels tall with its aspect kept, 255 inside.
cv::Mat pattern_front_mask(const templates::Pattern& pattern, int height = 160);

// A sleeved garment's front mask (pattern_front_mask) with both sleeves swung down by `deg` about
// the top of the body's sides, as a shirt is laid or worn with its arms hanging: the library's
// kimono sleeves stop at 44 degrees below horizontal, a photographed sleeve often hangs at 60-80.
// The body's half-width is taken at 90% of the height (a top's sides are straight there);
// everything outside it is sleeve. Padded below and on both sides, 255 inside.
cv::Mat lower_sleeves(const cv::Mat& front, double deg);

struct TemplateMatch {
  std::string name;                       // a garment of the sewn library
  double score = 0;                       // exp(-feature distance), in (0, 1]
  templates::ParameterValues parameters;  // fitted from the silhouette (all of the garment's)
};

// Every garment of the sewn library (gg/templates/garment_library.h) ranked by how well its front
// silhouette's shape features (silhouette_features.h) match the mask's, best first. Each garment's
// proportions (length, sleeve length, chest, hem, width, leg opening, sleeve angle, where it has
// them) are first fitted to the silhouette by a coordinate search within their documented ranges,
// so a long T-shirt is not mistaken for a dress for want of length. Throws InvalidInputError for an
// empty mask.
std::vector<TemplateMatch> rank_library_templates(const cv::Mat& mask);

}  // namespace gg
