#include "gg/geometry/sample_surface.h"

#include <cmath>
#include <vector>

#include <fmt/core.h>
#include <Eigen/Geometry>

#include "gg/core/errors.h"

namespace gg {

SurfaceSamples sample_surface(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                              int n, Rng& rng) {
  if (n < 0) throw InvalidInputError(fmt::format("sample_surface: negative sample count {}", n));
  const Eigen::Index nf = F.rows();
  const Eigen::Index nv = V.rows();
  // Cumulative face areas (twice the area; the factor cancels).
  std::vector<double> cdf(static_cast<std::size_t>(nf));
  double total = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= nv) {
        throw InvalidInputError(
            fmt::format("sample_surface: face {} references vertex {}, but there are {} vertices",
                        f, F(f, k), nv));
      }
    }
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double area2 = (b - a).cross(c - a).norm();
    total += std::isfinite(area2) ? area2 : 0.0;
    cdf[static_cast<std::size_t>(f)] = total;
  }
  SurfaceSamples s;
  s.face.resize(n);
  s.bary.resize(n, 3);
  s.points.resize(n, 3);
  if (n == 0) return s;
  if (!(total > 0.0)) throw InvalidInputError("sample_surface: the mesh has zero surface area");

  // Sorted uniforms in O(n) from normalised partial sums of exponential variates; sweeping them
  // through the CDF gives the face of every sample in face order.
  std::vector<double> u(static_cast<std::size_t>(n));
  double acc = 0.0;
  for (int i = 0; i < n; ++i) {
    acc += -std::log1p(-rng.uniform());
    u[static_cast<std::size_t>(i)] = acc;
  }
  acc += -std::log1p(-rng.uniform());
  const double scale = total / acc;
  Eigen::Index f = 0;
  for (int i = 0; i < n; ++i) {
    const double t = u[static_cast<std::size_t>(i)] * scale;  // in (0, total)
    while (f + 1 < nf && cdf[static_cast<std::size_t>(f)] <= t) ++f;
    // Never land on a zero-area face (possible only through rounding at the very end).
    while (f > 0 && cdf[static_cast<std::size_t>(f)] == cdf[static_cast<std::size_t>(f - 1)]) --f;
    s.face(i) = static_cast<int>(f);
    // Uniform point in a triangle (Osada et al. 2002).
    const double r1 = std::sqrt(rng.uniform());
    const double r2 = rng.uniform();
    s.bary.row(i) << 1.0 - r1, r1 * (1.0 - r2), r1 * r2;
  }
  s.points = sample_points(V, F, s.face, s.bary);
  return s;
}

MatX3d sample_points(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                     const Eigen::Ref<const Eigen::VectorXi>& face,
                     const Eigen::Ref<const MatX3d>& bary) {
  MatX3d P(face.size(), 3);
  for (Eigen::Index i = 0; i < face.size(); ++i) {
    const int f = face(i);
    P.row(i) =
        bary(i, 0) * V.row(F(f, 0)) + bary(i, 1) * V.row(F(f, 1)) + bary(i, 2) * V.row(F(f, 2));
  }
  return P;
}

void scatter_sample_gradient(const Eigen::Ref<const MatX3i>& F,
                             const Eigen::Ref<const Eigen::VectorXi>& face,
                             const Eigen::Ref<const MatX3d>& bary,
                             const Eigen::Ref<const MatX3d>& dE_dP, MatX3d& dE_dV) {
  for (Eigen::Index i = 0; i < face.size(); ++i) {
    const int f = face(i);
    for (int k = 0; k < 3; ++k) dE_dV.row(F(f, k)) += bary(i, k) * dE_dP.row(i);
  }
}

}  // namespace gg
