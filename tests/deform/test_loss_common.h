// Shared helpers for the loss tests: small test meshes and a central finite-difference check.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gg/core/rng.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::test {

// A closed barrel, wider in the middle than make_tube(0.3, 1.0, ...): the end-to-end tests' guide.
inline TriMesh barrel_guide() {
  return make_loft({{-0.5, 0.30, 0.30},
                    {-0.25, 0.45, 0.40},
                    {0.0, 0.55, 0.45},
                    {0.25, 0.45, 0.40},
                    {0.5, 0.30, 0.30}},
                   32, 4);
}

// Adds uniform noise of amplitude `amp` to every coordinate.
inline MatX3d jitter(const MatX3d& V, double amp, std::uint64_t seed) {
  Rng rng(seed);
  MatX3d out = V;
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    for (int k = 0; k < 3; ++k) out(i, k) += rng.uniform(-amp, amp);
  return out;
}

// A 1 by 1 grid (nx by ny cells) with in-plane and out-of-plane noise.
inline TriMesh perturbed_grid(int nx, int ny, std::uint64_t seed, double amp = 0.02) {
  TriMesh m = make_grid(1.0, 1.0, nx, ny);
  m.V = jitter(m.V, amp, seed);
  return m;
}

// Ordered boundary loop of make_grid(w, h, nx, ny) (counter-clockwise).
inline std::vector<int> grid_boundary_loop(int nx, int ny) {
  std::vector<int> loop;
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int i = 0; i < nx; ++i) loop.push_back(id(i, 0));
  for (int j = 0; j < ny; ++j) loop.push_back(id(nx, j));
  for (int i = nx; i > 0; --i) loop.push_back(id(i, ny));
  for (int j = ny; j > 0; --j) loop.push_back(id(0, j));
  return loop;
}

// The two boundary rings of make_tube(r, h, segments, rings), bottom then top.
inline std::vector<std::vector<int>> tube_loops(int segments, int rings) {
  std::vector<std::vector<int>> loops(2);
  for (int i = 0; i < segments; ++i) {
    loops[0].push_back(i);
    loops[1].push_back(rings * segments + i);
  }
  return loops;
}

inline MatX3d random_direction(Eigen::Index rows, Rng& rng) {
  MatX3d d(rows, 3);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (int k = 0; k < 3; ++k) d(i, k) = rng.normal();
  return d / d.norm();
}

// Largest relative error between the central difference (E(x+hd) - E(x-hd)) / 2h and <grad, d>
// over `dirs` random unit directions d. The relative error is measured against the gradient's
// norm, so directions nearly orthogonal to the gradient do not inflate it.
inline double fd_max_rel_error(const std::function<double(const MatX3d&)>& E, const MatX3d& x,
                               const MatX3d& grad, int dirs, double h, std::uint64_t seed) {
  Rng rng(seed);
  double worst = 0.0;
  const double gnorm = std::max(grad.norm(), 1e-300);
  for (int t = 0; t < dirs; ++t) {
    const MatX3d d = random_direction(x.rows(), rng);
    const double fd = (E(x + h * d) - E(x - h * d)) / (2.0 * h);
    const double an = (grad.array() * d.array()).sum();
    worst =
        std::max(worst, std::abs(fd - an) / std::max({std::abs(an), std::abs(fd), 1e-3 * gnorm}));
  }
  return worst;
}

// Rotation by `angle` radians about the unit axis.
inline Eigen::Matrix3d rotation(Eigen::Vector3d axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

}  // namespace gg::test
