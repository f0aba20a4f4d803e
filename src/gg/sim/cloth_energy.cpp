#include <Eigen/Geometry>

#include "gg/sim/cloth_energy.h"

#include <cmath>
#include <numbers>

namespace gg::sim {

double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi;
  while (a > pi) a -= 2 * pi;
  while (a <= -pi) a += 2 * pi;
  return a;
}

double dihedral_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d, Eigen::Matrix<double, 3, 4>* grad) {
  const Eigen::Vector3d e = b - a;
  const Eigen::Vector3d n1 = e.cross(c - a);   // face (a, b, c)
  const Eigen::Vector3d n2 = (a - b).cross(d - b);  // face (b, a, d)
  const double el = e.norm();
  const double n1s = n1.squaredNorm(), n2s = n2.squaredNorm();
  if (grad) grad->setZero();
  if (el <= 0 || n1s <= 0 || n2s <= 0) return 0;
  const double theta = std::atan2(n1.cross(n2).dot(e) / el, n1.dot(n2));
  if (grad) {
    // Bridson et al. 2003 (shared edge a->b, opposite c and d), normals n1 and n2 as above.
    const Eigen::Vector3d u1 = n1 / n1s, u2 = n2 / n2s;
    grad->col(2) = -el * u1;
    grad->col(3) = -el * u2;
    grad->col(0) = -(c - b).dot(e) / el * u1 - (d - b).dot(e) / el * u2;
    grad->col(1) = (c - a).dot(e) / el * u1 + (d - a).dot(e) / el * u2;
  }
  return theta;
}

double stretch_energy(const Eigen::Ref<const MatX3d>& V, const ClothModel& model, double k,
                      MatX3d* grad) {
  if (grad) grad->setZero(V.rows(), 3);
  double energy = 0;
  for (int e = 0; e < model.E.rows(); ++e) {
    const int i = model.E(e, 0), j = model.E(e, 1);
    const Eigen::Vector3d dx = V.row(j) - V.row(i);
    const double l = dx.norm(), l0 = model.rest_length(e);
    if (l0 <= 0) continue;
    const double s = (l - l0) / l0;
    const double w = k * model.edge_area(e);
    energy += 0.5 * w * s * s;
    if (grad && l > 0) {
      const Eigen::Vector3d g = w * s / l0 * dx / l;
      grad->row(j) += g.transpose();
      grad->row(i) -= g.transpose();
    }
  }
  return energy;
}

double bending_energy(const Eigen::Ref<const MatX3d>& V, const ClothModel& model, double k_b,
                      MatX3d* grad) {
  if (grad) grad->setZero(V.rows(), 3);
  double energy = 0;
  Eigen::Matrix<double, 3, 4> g;
  for (int h = 0; h < model.H.rows(); ++h) {
    const double theta = dihedral_angle(V.row(model.H(h, 0)), V.row(model.H(h, 1)),
                                        V.row(model.H(h, 2)), V.row(model.H(h, 3)),
                                        grad ? &g : nullptr);
    const double dtheta = wrap_angle(theta - model.rest_angle(h));
    const double w = k_b * model.hinge_weight(h);
    energy += 0.5 * w * dtheta * dtheta;
    if (grad) {
      for (int k = 0; k < 4; ++k) grad->row(model.H(h, k)) += w * dtheta * g.col(k).transpose();
    }
  }
  return energy;
}

}  // namespace gg::sim
