// Procedural garment-shaped open surfaces with known openings, for tests, benchmarks and the
// demo. Each garment is two identical sewing panels (front and back) cut from a 2D outline,
// meshed with well-shaped triangles, stitched along the seams and rounded apart so the openings
// (neck, sleeves, hem, waist, legs) stay open. Y is up, the front faces +Z, units are metres.
// The panels' 2D coordinates are the UV layout (front on the left half, back on the right).
#pragma once

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct GarmentShapeOptions {
  // Target edge length in metres (the resolution). A T-shirt has about 1.85 / edge_length^2
  // faces: 0.0182 gives 5508 faces, 0.0066 gives 42782.
  double edge_length = 0.02;
  // Laplacian relaxation passes over the interior panel vertices (improves the triangles next to
  // the outline).
  int smoothing_iterations = 8;
};

// Face groups: 0 = "front", 1 = "back". All shapes are manifold, one component, consistently
// oriented (normals outward), free of self-intersections, with a 1st-percentile minimum angle of
// at least 25 degrees. Throws InvalidInputError for edge_length outside [0.002, 0.1].

// T-shirt, 0.7 m tall, 4 openings: neck, two sleeves, hem.
TriMesh make_tshirt_mesh(const GarmentShapeOptions& options = {});
// T-shirt dress, 1.05 m tall, 4 openings: neck, two short sleeves, hem (fitted waist, A-line
// skirt; sized for an adult of about 1.70 m: bodice half-width 0.245 m, hem half-width 0.42 m).
TriMesh make_tshirt_dress_mesh(const GarmentShapeOptions& options = {});
// Trousers, 1.0 m tall, 3 openings: waist, two legs.
TriMesh make_trousers_mesh(const GarmentShapeOptions& options = {});
// A-line skirt, 0.6 m tall, 2 openings: waist, hem.
TriMesh make_skirt_mesh(const GarmentShapeOptions& options = {});
// Sleeveless dress, 1.2 m tall, 4 openings: neck, two armholes, hem.
TriMesh make_dress_mesh(const GarmentShapeOptions& options = {});
// Tank top, 0.66 m tall, 4 openings: neck, two armholes, hem.
TriMesh make_tank_top_mesh(const GarmentShapeOptions& options = {});

// Example guides: coarse watertight meshes of the kind an image-to-3D tool produces (openings
// closed), in metres, Y up. A sleeveless A-line dress lofted through elliptical sections
// (1.2 m tall), and a long flared tunic with short sleeves (a coarse T-shirt stretched below the
// chest, flared toward the hem, its openings closed by fans).
TriMesh make_dress_guide_mesh();
TriMesh make_tunic_guide_mesh();

}  // namespace gg
