// Garment resizing as in Garment3DGen: an isotropic scale, or per-measure scales taken from
// measurements on the garment, applied as one axis-aligned scale about the bounding-box centre.
// UVs, topology and element order are kept; the resized mesh is itself the new rest shape (its
// rest lengths and bending rest angles are those of the resized geometry), so it simulates on
// another body as made.
#pragma once

#include <map>
#include <string>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::sim {

// Measurements of a garment (V in metres, Y up, front +Z):
//   length: vertical extent (max y - min y);
//   width:  extent along X;
//   chest:  girth at chest height: the perimeter of the convex hull, in the XZ plane, of the
//           garment's cross-section by the plane y = top - 0.25 * length (where a top's chest or a
//           skirt's/trousers' hip line lies);
//   hem:    the same girth at y = bottom + 0.02 * length.
struct GarmentMeasures {
  double length = 0, width = 0, chest = 0, hem = 0;
};
GarmentMeasures measure_garment(const Eigen::Ref<const MatX3d>& V,
                                const Eigen::Ref<const MatX3i>& F);

// Per-axis scale (x, y, z) that brings the named measures to their targets (m): chest and hem
// scale X and Z together, width scales X (and Z by the same factor unless chest/hem is given),
// length scales Y. Measures not named leave their axes unchanged. Throws InvalidInputError for
// unknown names, non-positive targets, chest and hem together, or a measure the garment lacks.
Eigen::Vector3d scale_for_measures(const GarmentMeasures& current,
                                   const std::map<std::string, double>& targets);

// Parses "chest=0.96,length=0.70" (metres); InvalidInputError names `option` on bad syntax.
std::map<std::string, double> parse_measures(const std::string& text, const std::string& option);

// V scaled by diag(scale) about the centre of its bounding box.
MatX3d scale_about_centre(const Eigen::Ref<const MatX3d>& V, const Eigen::Vector3d& scale);

}  // namespace gg::sim
