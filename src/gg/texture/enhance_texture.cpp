#include "gg/texture/enhance_texture.h"

#include <cmath>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/render/camera.h"
#include "gg/texture/back_project.h"
#include "gg/texture/fill_atlas.h"
#include "gg/texture/texel_geometry.h"
#include "gg/texture/textured_render.h"

namespace gg {

nlohmann::json enhance_texture(const TriMesh& mesh, cv::Mat* texture, Painter& enhancer,
                               const std::string& prompt, const EnhanceOptions& o) {
  if (!mesh.has_uvs()) throw InvalidInputError("enhance: the mesh has no UVs");
  if (!texture || texture->empty() || texture->type() != CV_8UC3 || texture->rows != texture->cols)
    throw InvalidInputError("enhance: the texture must be a square 8-bit BGR atlas");
  if (o.views < 1 || o.view_size < 16) throw InvalidInputError("enhance: views must be >= 1, view_size >= 16");
  const int size = texture->rows;
  const TexelGeometry g = compute_texel_geometry(mesh, size);
  const std::size_t n = g.texels.size();
  TexelColors colors(n);
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double fov = 40.0;
  const double dist = 1.15 * 0.5 * (hi - lo).norm() / std::sin(0.5 * fov * M_PI / 180.0);
  VisibilityOptions vo;
  vo.grazing_cos = o.grazing_cos;
  nlohmann::json views = nlohmann::json::array();
  for (int v = 0; v < o.views; ++v) {
    const double az = 360.0 * v / o.views;
    const Camera cam = orbit_camera(az, o.elevation_deg, dist, fov, o.view_size, o.view_size, centre);
    const TexturedRender r = render_textured(mesh, *texture, cam, {0, 0, 0});
    ViewRequest req;
    req.render = r.color;
    req.mask = r.mask;
    req.unpainted = r.mask.clone();
    req.depth = r.depth;
    req.camera = cam;
    req.index = v;
    req.prompt = fmt::format("{}, seen from azimuth {:.0f} deg", prompt, az);
    const cv::Mat enhanced = enhancer.paint(req);
    if (enhanced.size() != r.color.size() || enhanced.type() != CV_8UC3)
      throw Error(fmt::format("enhancer {}: returned an image of the wrong size or type", enhancer.name()));
    const ViewVisibility vis = visible_texels(mesh, g, cam, r.mask, vo);
    back_project(vis, enhanced, false, &colors, o.cosine_power);
    views.push_back({{"name", fmt::format("enhance_{:02d}", v)}, {"azimuth_deg", az},
                     {"elevation_deg", o.elevation_deg}, {"visible_texels", vis.texel.size()}});
  }
  std::size_t changed = 0;
  cv::Mat filled = cv::Mat::zeros(size, size, CV_8U);
  for (std::size_t k = 0; k < n; ++k) {
    const int t = g.texels[k];
    filled.at<uchar>(t / size, t % size) = 255;
    if (!colors.painted(k)) continue;
    const cv::Vec3d c = colors.color(k);
    texture->at<cv::Vec3b>(t / size, t % size) = cv::Vec3b(
        cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]), cv::saturate_cast<uchar>(c[2]));
    ++changed;
  }
  // The gutter around each chart follows the new colours.
  cv::Mat pad_mask = filled.clone();
  cv::Mat padded = texture->clone();
  pad_atlas(&padded, &pad_mask, o.padding);
  padded.copyTo(*texture, pad_mask & ~filled);
  return {{"enhancer", enhancer.name()}, {"views", views},
          {"enhanced_fraction", n ? double(changed) / double(n) : 0.0}};
}

}  // namespace gg
