// Cameras of the differentiable renderer: perspective and orthographic look-at cameras, the
// random sampler used for 2D supervision and fixed orbits for turntables. Shared frame: meshes are
// normalised with bounding-box centre at 0 and longest side 2, Y up, front facing +Z.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/core/rng.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

enum class Projection { kPerspective, kOrthographic };

// Pixel convention used throughout gg/render: images are row-major with row 0 at the top; pixel
// (x, y) covers [x, x+1) x [y, y+1) and its centre is (x + 0.5, y + 0.5). World +Y maps to image up.
struct Camera {
  Projection projection = Projection::kPerspective;
  Eigen::Vector3d eye{0.0, 0.0, 4.0};
  Eigen::Vector3d target{0.0, 0.0, 0.0};
  Eigen::Vector3d up{0.0, 1.0, 0.0};
  double fov_y_deg = 40.0;        // perspective: vertical field of view in degrees
  double ortho_half_height = 1.2;  // orthographic: half of the visible height in world units
  double near_plane = 0.05;
  double far_plane = 100.0;
  int width = 256;
  int height = 256;

  // World -> camera (right-handed, camera looks down its -Z).
  Eigen::Matrix4d view_matrix() const;
  // Camera -> clip (OpenGL conventions: NDC in [-1, 1]^3, w = distance along the view axis for
  // perspective, w = 1 for orthographic).
  Eigen::Matrix4d projection_matrix() const;
  // World -> clip.
  Eigen::Matrix4d view_projection() const { return projection_matrix() * view_matrix(); }
  // Unit viewing direction (from the eye toward the target).
  Eigen::Vector3d forward() const { return (target - eye).normalized(); }
  // Continuous pixel coordinates (see the convention above) of a world point in front of the camera.
  Eigen::Vector2d project_to_pixel(const Eigen::Vector3d& p) const;
};

using MatX4d = Eigen::Matrix<double, Eigen::Dynamic, 4>;

// Clip-space positions (#V by 4) of world positions V (#V by 3) seen by `camera`.
MatX4d clip_positions(const Eigen::Ref<const MatX3d>& V, const Camera& camera);
// Backward of clip_positions: adds dL/dV (#V by 3) for a given dL/dclip (#V by 4).
void clip_positions_backward(const Camera& camera, const Eigen::Ref<const MatX4d>& d_clip,
                             MatX3d* d_V);

Camera make_perspective_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                               const Eigen::Vector3d& up, double fov_y_deg, int width, int height);
Camera make_orthographic_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                const Eigen::Vector3d& up, double half_height, int width,
                                int height);

// Random cameras for 2D supervision, looking at `target` from a sphere around it. Azimuth is
// uniform over the full circle (0 = looking at the front, from +Z); elevation is drawn from a
// normal distribution N(0, elevation_sigma_deg) clamped to +-elevation_max_deg, which biases the
// views toward the horizon where garments show their outline. Defaults frame a normalised mesh
// (longest side 2) completely: at the closest radius and narrowest field of view the visible
// half-height at the target is 3.5 * tan(20 deg) = 1.27.
struct CameraSamplerOptions {
  double elevation_sigma_deg = 20.0;
  double elevation_max_deg = 60.0;
  double radius_min = 3.5;
  double radius_max = 4.5;
  double fov_min_deg = 40.0;
  double fov_max_deg = 50.0;
  int width = 256;
  int height = 256;
  Eigen::Vector3d target{0.0, 0.0, 0.0};
};

std::vector<Camera> sample_cameras(Rng& rng, int k, const CameraSamplerOptions& options = {});

// Camera on a sphere around `target`: azimuth 0 looks at the front (eye on +Z), positive azimuth
// turns the eye toward +X; positive elevation raises it toward +Y.
Camera orbit_camera(double azimuth_deg, double elevation_deg, double radius, double fov_y_deg,
                    int width, int height, const Eigen::Vector3d& target = Eigen::Vector3d::Zero());

// n cameras evenly spaced in azimuth (starting at the front) at a fixed elevation: a turntable.
struct TurntableOptions {
  double elevation_deg = 15.0;
  double radius = 4.0;
  double fov_y_deg = 40.0;
  int width = 512;
  int height = 512;
};
std::vector<Camera> turntable_cameras(int n, const TurntableOptions& options = {});

}  // namespace gg
