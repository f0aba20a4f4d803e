#include "gg/render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "gg/core/errors.h"

namespace gg {
namespace {
double deg2rad(double d) { return d * std::numbers::pi / 180.0; }
}  // namespace

Eigen::Matrix4d Camera::view_matrix() const {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-12) s = f.cross(Eigen::Vector3d(0.0, 0.0, 1.0));  // looking along up
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.block<1, 3>(0, 0) = s.transpose();
  M.block<1, 3>(1, 0) = u.transpose();
  M.block<1, 3>(2, 0) = -f.transpose();
  M(0, 3) = -s.dot(eye);
  M(1, 3) = -u.dot(eye);
  M(2, 3) = f.dot(eye);
  return M;
}

Eigen::Matrix4d Camera::projection_matrix() const {
  const double aspect = double(width) / double(height);
  const double n = near_plane, f = far_plane;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  if (projection == Projection::kPerspective) {
    const double t = 1.0 / std::tan(0.5 * deg2rad(fov_y_deg));
    P(0, 0) = t / aspect;
    P(1, 1) = t;
    P(2, 2) = -(f + n) / (f - n);
    P(2, 3) = -2.0 * f * n / (f - n);
    P(3, 2) = -1.0;
  } else {
    const double h = ortho_half_height, w = h * aspect;
    P(0, 0) = 1.0 / w;
    P(1, 1) = 1.0 / h;
    P(2, 2) = -2.0 / (f - n);
    P(2, 3) = -(f + n) / (f - n);
    P(3, 3) = 1.0;
  }
  return P;
}

Eigen::Vector2d Camera::project_to_pixel(const Eigen::Vector3d& p) const {
  const Eigen::Vector4d c = view_projection() * p.homogeneous();
  return {(c.x() / c.w() + 1.0) * 0.5 * width, (1.0 - c.y() / c.w()) * 0.5 * height};
}

MatX4d clip_positions(const Eigen::Ref<const MatX3d>& V, const Camera& camera) {
  const Eigen::Matrix4d M = camera.view_projection();
  MatX4d clip = (V * M.block<4, 3>(0, 0).transpose()).rowwise() + M.col(3).transpose();
  return clip;
}

void clip_positions_backward(const Camera& camera, const Eigen::Ref<const MatX4d>& d_clip,
                             MatX3d* d_V) {
  const Eigen::Matrix4d M = camera.view_projection();
  *d_V += d_clip * M.block<4, 3>(0, 0);
}

Camera make_perspective_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                               const Eigen::Vector3d& up, double fov_y_deg, int width, int height) {
  if (width < 1 || height < 1) throw InvalidInputError("camera: image size must be positive");
  if (!(fov_y_deg > 0.0 && fov_y_deg < 180.0))
    throw InvalidInputError("camera: field of view must be in (0, 180) degrees");
  Camera c;
  c.projection = Projection::kPerspective;
  c.eye = eye;
  c.target = target;
  c.up = up;
  c.fov_y_deg = fov_y_deg;
  c.width = width;
  c.height = height;
  return c;
}

Camera make_orthographic_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                const Eigen::Vector3d& up, double half_height, int width,
                                int height) {
  if (width < 1 || height < 1) throw InvalidInputError("camera: image size must be positive");
  if (!(half_height > 0.0)) throw InvalidInputError("camera: orthographic half height must be > 0");
  Camera c;
  c.projection = Projection::kOrthographic;
  c.eye = eye;
  c.target = target;
  c.up = up;
  c.ortho_half_height = half_height;
  c.width = width;
  c.height = height;
  return c;
}

Camera orbit_camera(double azimuth_deg, double elevation_deg, double radius, double fov_y_deg,
                    int width, int height, const Eigen::Vector3d& target) {
  const double az = deg2rad(azimuth_deg), el = deg2rad(elevation_deg);
  const Eigen::Vector3d dir(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  return make_perspective_camera(target + radius * dir, target, Eigen::Vector3d::UnitY(), fov_y_deg,
                                 width, height);
}

std::vector<Camera> sample_cameras(Rng& rng, int k, const CameraSamplerOptions& o) {
  if (k < 0) throw InvalidInputError("sample_cameras: negative number of cameras");
  if (o.radius_min <= 0.0 || o.radius_max < o.radius_min || o.fov_min_deg <= 0.0 ||
      o.fov_max_deg < o.fov_min_deg || o.fov_max_deg >= 180.0)
    throw InvalidInputError("sample_cameras: invalid radius or field-of-view range");
  std::vector<Camera> cams;
  cams.reserve(k);
  for (int i = 0; i < k; ++i) {
    const double az = rng.uniform(0.0, 360.0);
    const double el = std::clamp(rng.normal() * o.elevation_sigma_deg, -o.elevation_max_deg,
                                 o.elevation_max_deg);
    const double r = rng.uniform(o.radius_min, o.radius_max);
    const double fov = rng.uniform(o.fov_min_deg, o.fov_max_deg);
    cams.push_back(orbit_camera(az, el, r, fov, o.width, o.height, o.target));
  }
  return cams;
}

std::vector<Camera> turntable_cameras(int n, const TurntableOptions& o) {
  if (n < 1) throw InvalidInputError("turntable_cameras: need at least one view");
  std::vector<Camera> cams;
  for (int i = 0; i < n; ++i)
    cams.push_back(orbit_camera(360.0 * i / n, o.elevation_deg, o.radius, o.fov_y_deg, o.width,
                                o.height));
  return cams;
}

}  // namespace gg
