#include "gg/texture/textured_render.h"

#include <algorithm>
#include <cmath>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/geometry/align.h"
#include "gg/geometry/vertex_normals.h"
#include "gg/render/interpolate.h"
#include "gg/render/rasterize.h"
#include "gg/texture/texel_geometry.h"

namespace gg {

cv::Vec3d sample_bilinear(const cv::Mat& image, double px, double py) {
  const double fx = std::clamp(px - 0.5, 0.0, double(image.cols - 1));
  const double fy = std::clamp(py - 0.5, 0.0, double(image.rows - 1));
  const int x0 = int(fx), y0 = int(fy);
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const double ax = fx - x0, ay = fy - y0;
  const cv::Vec3b& a = image.at<cv::Vec3b>(y0, x0);
  const cv::Vec3b& b = image.at<cv::Vec3b>(y0, x1);
  const cv::Vec3b& c = image.at<cv::Vec3b>(y1, x0);
  const cv::Vec3b& d = image.at<cv::Vec3b>(y1, x1);
  cv::Vec3d r;
  for (int k = 0; k < 3; ++k)
    r[k] = (1 - ay) * ((1 - ax) * a[k] + ax * b[k]) + ay * ((1 - ax) * c[k] + ax * d[k]);
  return r;
}

TexturedRender render_textured(const TriMesh& mesh, const cv::Mat& texture, const Camera& camera,
                               const cv::Vec3b& background, double shade) {
  if (!texture.empty() && texture.type() != CV_8UC3)
    throw InvalidInputError("render_textured: texture must be 8-bit BGR");
  const int W = camera.width, H = camera.height;
  const MatX4d clip = clip_positions(mesh.V, camera);
  Rasterizer rasterizer;
  RasterOutput rast;
  rasterizer.rasterize(clip, mesh.F, W, H, &rast);
  const bool textured = mesh.has_uvs() && !texture.empty();
  std::vector<double> uv;
  if (textured) uv = interpolate(MatXd(mesh.UV), mesh.FUV, rast);
  std::vector<double> eye_depth = interpolate(MatXd(((mesh.V.rowwise() - camera.eye.transpose()) *
                                                     camera.forward())),
                                              mesh.F, rast);
  MatX3d VN;
  if (shade > 0) VN = vertex_normals(mesh.V, mesh.F);
  const Eigen::Vector3d fwd = camera.forward();

  TexturedRender r;
  r.color = cv::Mat(H, W, CV_8UC3, background);
  r.mask = cv::Mat::zeros(H, W, CV_8U);
  r.uv = cv::Mat::zeros(H, W, CV_32FC2);
  r.depth = cv::Mat::zeros(H, W, CV_32F);
  parallel_for(H, [&](std::size_t b, std::size_t e) {
    for (int y = int(b); y < int(e); ++y) {
      for (int x = 0; x < W; ++x) {
        const std::size_t p = std::size_t(y) * W + x;
        const int f = rast.tri[p];
        if (f < 0) continue;
        r.mask.at<uchar>(y, x) = 255;
        r.depth.at<float>(y, x) = float(eye_depth[p]);
        cv::Vec3d c(160, 160, 160);
        if (textured) {
          const double u = uv[2 * p], v = uv[2 * p + 1];
          r.uv.at<cv::Vec2f>(y, x) = cv::Vec2f(float(u), float(v));
          c = sample_bilinear(texture, u * texture.cols, (1.0 - v) * texture.rows);
        }
        if (shade > 0) {
          const double bu = rast.bary[2 * p], bv = rast.bary[2 * p + 1];
          const Eigen::Vector3d n = bu * VN.row(mesh.F(f, 0)).transpose() +
                                    bv * VN.row(mesh.F(f, 1)).transpose() +
                                    (1 - bu - bv) * VN.row(mesh.F(f, 2)).transpose();
          const double l = std::abs(n.normalized().dot(fwd));
          c *= (1.0 - shade) + shade * l;
        }
        r.color.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(c[0] + 0.5),
                                                cv::saturate_cast<uchar>(c[1] + 0.5),
                                                cv::saturate_cast<uchar>(c[2] + 0.5));
      }
    }
  }, 8);
  return r;
}

std::vector<cv::Mat> render_textured_turntable(const TriMesh& mesh, const cv::Mat& texture,
                                               int views, int size, double elevation_deg) {
  if (views < 1) throw InvalidInputError("render_textured_turntable: need at least one view");
  TriMesh m = mesh;
  m.V = unit_box_frame(mesh.V).to_frame(mesh.V);
  TurntableOptions t;
  t.elevation_deg = elevation_deg;
  t.width = t.height = size;
  std::vector<cv::Mat> out;
  for (const Camera& c : turntable_cameras(views, t))
    out.push_back(render_textured(m, texture, c, {255, 255, 255}, 0.35).color);
  return out;
}

}  // namespace gg
