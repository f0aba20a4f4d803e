// Procedural meshes with known topology and geometry, used by tests, benchmarks and the demo.
// All are counter-clockwise seen from outside / from +Z, and carry UVs.
#pragma once

#include <vector>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// A w by h rectangle in the XY plane centred at the origin, nx by ny quads each split in two.
// Euler characteristic 1, one boundary loop of perimeter 2(w+h).
TriMesh make_grid(double w, double h, int nx, int ny);

// A square of side `size` with a square hole of side `hole` in the middle (both centred at the
// origin, in the XY plane); n cells along each side. Two boundary loops (perimeters 4*size and
// 4*hole), Euler characteristic 0. Requires hole/size to be a multiple of 1/n with matching parity.
TriMesh make_plane_with_hole(double size, double hole, int n);

// An open cylinder of radius r around the Y axis, from y=-h/2 to y=h/2, `segments` around and
// `rings` along. Two boundary loops, Euler characteristic 0.
TriMesh make_tube(double r, double h, int segments, int rings);

// A UV sphere of radius r (watertight, Euler characteristic 2; UVs with a seam).
TriMesh make_sphere(double r, int segments, int rings);

// An icosphere of radius r subdivided `levels` times (watertight, well-shaped triangles).
TriMesh make_icosphere(double r, int levels);

}  // namespace gg

namespace gg {

// One elliptical cross-section of a lofted solid: at height y, half-widths rx (along X) and rz
// (along Z), centred on the Y axis.
struct LoftSection {
  double y, rx, rz;
};

// A watertight solid lofted through elliptical sections (ordered by increasing y), closed by a
// pole below the first and above the last section: a coarse "guide" of a garment-like shape
// (e.g. the body of a dress). `segments` around, `subdivisions` rings between two sections.
// Euler characteristic 2.
TriMesh make_loft(const std::vector<LoftSection>& sections, int segments, int subdivisions);

}  // namespace gg

namespace gg {

// Closes every boundary loop of `m` with a fan around a new vertex at the loop's centroid, making
// an open garment watertight the way a reconstruction's caps do. UVs, normals and groups are
// dropped (the result is a guide, not a template).
TriMesh close_openings(const TriMesh& m);

}  // namespace gg
