#include "gg/texture/back_project.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/render/rasterize.h"
#include "gg/texture/textured_render.h"

namespace gg {

ViewVisibility visible_texels(const TriMesh& mesh, const TexelGeometry& g, const Camera& camera,
                              const cv::Mat& mask, const VisibilityOptions& o) {
  const int W = camera.width, H = camera.height;
  if (!mask.empty() && (mask.cols != W || mask.rows != H || mask.type() != CV_8U))
    throw InvalidInputError("visible_texels: mask must be 8-bit, of the camera's size");
  const MatX4d clip = clip_positions(mesh.V, camera);
  Rasterizer rasterizer;
  RasterOutput rast;
  rasterizer.rasterize(clip, mesh.F, W, H, &rast);

  double tol = o.depth_tolerance;
  if (tol <= 0) {
    const Eigen::Vector3d diag = mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff();
    tol = 0.002 * diag.norm();
  }
  const bool ortho = camera.projection == Projection::kOrthographic;
  const Eigen::Matrix4d VP = camera.view_projection();
  const Eigen::Vector3d fwd = camera.forward();
  const double tan_half = std::tan(0.5 * camera.fov_y_deg * M_PI / 180.0);
  const double ortho_pixel = 2.0 * camera.ortho_half_height / H;

  const std::size_t n = g.texels.size();
  const std::size_t chunk = 4096;
  std::vector<ViewVisibility> parts(num_chunks(n, chunk));
  parallel_chunks(n, chunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    ViewVisibility& out = parts[c];
    for (std::size_t k = b; k < e; ++k) {
      const Eigen::Vector3d P = g.point.row(k).transpose();
      const Eigen::Vector3d dir = ortho ? fwd : Eigen::Vector3d((P - camera.eye).normalized());
      const double cosv = std::abs(g.normal.row(k).dot(dir));
      if (cosv < o.grazing_cos) continue;
      const Eigen::Vector4d q = VP * P.homogeneous();
      if (q[3] <= 0) continue;
      const double px = (q[0] / q[3] + 1.0) * 0.5 * W, py = (1.0 - q[1] / q[3]) * 0.5 * H;
      const int ix = int(std::floor(px)), iy = int(std::floor(py));
      if (ix < 0 || iy < 0 || ix >= W || iy >= H) continue;
      if (!mask.empty() && !mask.at<uchar>(iy, ix)) continue;
      // Depth test: the point moved toward the eye by the tolerance must not be behind the
      // z-buffer. The tolerance grows with the slope (a pixel centre sees a different depth of a
      // slanted surface than the texel's point).
      const double dist = ortho ? 0.0 : (P - camera.eye).dot(fwd);
      const double pixel_world = ortho ? ortho_pixel : 2.0 * dist * tan_half / H;
      const double slope = std::sqrt(std::max(0.0, 1.0 - cosv * cosv)) / cosv;
      const double t = tol + 0.75 * pixel_world * slope;
      const Eigen::Vector4d q2 = VP * (P - t * dir).homogeneous();
      const double z2 = q2[2] / q2[3];
      const double zb = rast.depth[std::size_t(iy) * W + ix];
      if (std::isfinite(zb) && z2 > zb) continue;
      out.texel.push_back(int(k));
      out.cosine.push_back(float(cosv));
      out.px.push_back(float(px));
      out.py.push_back(float(py));
    }
  });
  ViewVisibility vis;
  for (const ViewVisibility& p : parts) {
    vis.texel.insert(vis.texel.end(), p.texel.begin(), p.texel.end());
    vis.cosine.insert(vis.cosine.end(), p.cosine.begin(), p.cosine.end());
    vis.px.insert(vis.px.end(), p.px.begin(), p.px.end());
    vis.py.insert(vis.py.end(), p.py.begin(), p.py.end());
  }
  return vis;
}

int back_project(const ViewVisibility& vis, const cv::Mat& image, bool only_better,
                 TexelColors* colors, double cosine_power) {
  if (image.type() != CV_8UC3) throw InvalidInputError("back_project: image must be 8-bit BGR");
  int newly = 0;
  for (std::size_t i = 0; i < vis.texel.size(); ++i) {
    const int k = vis.texel[i];
    const float c = vis.cosine[i];
    if (only_better && c <= colors->best[k]) continue;
    if (!colors->painted(k)) ++newly;
    const double w = cosine_power == 1.0 ? double(c) : std::pow(double(c), cosine_power);
    colors->sum[k] += w * sample_bilinear(image, vis.px[i], vis.py[i]);
    colors->weight[k] += w;
    colors->best[k] = std::max(colors->best[k], c);
  }
  return newly;
}

}  // namespace gg
