// How two sewn panels are rounded apart into a wearable shape: a point at distance d from the
// nearest seam moves off the seam over a quarter circle of radius R (vertical tangent at the seam,
// so front and back meet smoothly), then rises by up to `bulge` over the distance `spread`; the
// in-plane shortening the roll causes is given back over 3 R, so a panel's interior keeps its 2D
// shape. Used by the procedural shapes (mesh/garment_shapes) and the sewn templates (templates/).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gg {

struct SeamRolloff {
  double roll;    // R, the roll radius (at least the mesh's edge length, see seam_offset)
  double bulge;   // the most a panel rises above the roll
  double spread;  // the distance over which it rises
};

struct SeamOffset {
  double along;  // in-plane distance from the seam point, along the panel
  double out;    // distance out of the panel's plane
};

// The offset of a point at distance d >= 0 from its nearest seam. `min_roll` (the edge length)
// keeps the roll at least one triangle wide, otherwise the faces on either side of a seam tilt
// past 45 degrees and fold onto each other.
inline SeamOffset seam_offset(double d, const SeamRolloff& r, double min_roll) {
  const double R = std::max(r.roll, min_roll), L1 = 0.5 * std::numbers::pi * R, c = L1 - R,
               T = 3.0 * R;
  if (d <= L1) return {R * (1 - std::cos(d / R)), R * std::sin(d / R)};
  const double t = std::clamp((d - L1) / T, 0.0, 1.0);
  const double e = (d - L1) / r.spread;
  return {d - c * (1 - t * t * (3 - 2 * t)), R + r.bulge * (1 - std::exp(-e * e))};
}

}  // namespace gg
