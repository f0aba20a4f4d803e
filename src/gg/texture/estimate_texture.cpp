#include "gg/texture/estimate_texture.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/parallel.h"
#include "gg/texture/back_project.h"
#include "gg/texture/fabric_print.h"
#include "gg/texture/fill_atlas.h"
#include "gg/texture/texel_geometry.h"
#include "gg/texture/textured_render.h"

namespace gg {

Camera mirrored_back_camera(const Camera& front) {
  Camera c = front;
  // Reflect the eye through the target's z: same distance, looking toward +Z. The camera's right
  // vector becomes -X, which is exactly the horizontal flip of the front image.
  c.eye.z() = 2.0 * front.target.z() - front.eye.z();
  return c;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The atlas so far (painted texels; the rest black) and its painted mask, padded a few texels so
// that bilinear lookups at chart borders stay on painted colours.
void current_atlas(const TexelGeometry& g, const TexelColors& colors, int pad, cv::Mat* atlas,
                   cv::Mat* painted) {
  *atlas = cv::Mat::zeros(g.size, g.size, CV_8UC3);
  *painted = cv::Mat::zeros(g.size, g.size, CV_8U);
  for (std::size_t k = 0; k < g.texels.size(); ++k) {
    if (!colors.painted(k)) continue;
    const int t = g.texels[k];
    const cv::Vec3d c = colors.color(k);
    atlas->at<cv::Vec3b>(t / g.size, t % g.size) =
        cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                  cv::saturate_cast<uchar>(c[2]));
    painted->at<uchar>(t / g.size, t % g.size) = 255;
  }
  pad_atlas(atlas, painted, pad);
}

}  // namespace

TextureResult estimate_texture(const TriMesh& mesh, const cv::Mat& image, const cv::Mat& mask_in,
                               const PixelFromXy& A, const TextureInputs& extra,
                               const TextureOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (image.empty() || image.type() != CV_8UC3)
    throw InvalidInputError("texture: the image must be 8-bit BGR");
  if (!mask_in.empty() && (mask_in.size() != image.size() || mask_in.type() != CV_8U))
    throw InvalidInputError("texture: the mask must be 8-bit and of the image's size");
  if (!extra.back_image.empty() &&
      (extra.back_image.size() != image.size() || extra.back_image.type() != CV_8UC3))
    throw InvalidInputError("texture: the back image must be 8-bit BGR and of the front image's size");
  if (o.size < kMinTextureSize || o.size > kMaxTextureSize)
    throw UsageError(fmt::format("texture: the atlas size must be {}..{}, got {}", kMinTextureSize,
                                 kMaxTextureSize, o.size));
  if (o.padding < 0 || o.max_views < 0 || o.view_size < 16)
    throw InvalidInputError("texture: padding and max_views must be >= 0, view_size >= 16");
  validate(mesh, "texture");
  const int W = image.cols, H = image.rows;
  nlohmann::json report;
  report["atlas_size"] = o.size;
  report["padding"] = o.padding;

  const TexelGeometry g = compute_texel_geometry(mesh, o.size);
  const std::size_t n = g.texels.size();
  report["covered_texels"] = n;
  report["time_texel_geometry_s"] = seconds_since(t0);
  TexelColors colors(n);
  auto painted_fraction = [&] {
    std::size_t c = 0;
    for (std::size_t k = 0; k < n; ++k) c += colors.painted(k);
    return n ? double(c) / n : 0.0;
  };

  // The mask, eroded so that samples never mix in the outline's colour (background, shadow,
  // anti-aliasing): by edge_erosion of the garment's size, at least one pixel.
  const cv::Mat full_mask =
      mask_in.empty() ? cv::Mat(image.size(), CV_8U, cv::Scalar(255)) : cv::Mat(mask_in != 0);
  cv::Mat mask = full_mask;
  {
    const cv::Rect box = cv::boundingRect(full_mask);
    const int r = std::max(1, int(std::lround(o.edge_erosion * std::max(box.width, box.height))));
    cv::Mat eroded;
    cv::erode(mask, eroded, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
    if (cv::countNonZero(eroded) > 0) mask = eroded;
    report["input_mask_erosion_px"] = r;
  }

  double zmax = 1.0;
  for (int i = 0; i < mesh.V.rows(); ++i) zmax = std::max(zmax, std::abs(mesh.V(i, 2)));
  const Camera front = image_camera(A, W, H, 2.0 * zmax + 1.0);
  VisibilityOptions vo;
  vo.grazing_cos = o.grazing_cos;
  VisibilityOptions vo_input = vo;
  vo_input.grazing_cos = std::max(o.grazing_cos, o.input_grazing_cos);
  nlohmann::json views = nlohmann::json::array();

  {
    const ViewVisibility vis = visible_texels(mesh, g, front, mask, vo_input);
    const int added = back_project(vis, image, false, &colors, o.cosine_power);
    views.push_back({{"name", "front"}, {"source", "input image"}, {"visible_texels", vis.texel.size()},
                     {"new_texels", added}, {"painted_fraction", painted_fraction()}});
  }
  if (!extra.back_image.empty() || o.mirrored_back) {
    const Camera back = mirrored_back_camera(front);
    cv::Mat back_image, back_mask;
    std::string source = "back image";
    if (!extra.back_image.empty()) {
      back_image = extra.back_image;
    } else if (o.back_without_print) {
      const FabricPrint fp = separate_fabric_print(image, full_mask);
      cv::flip(fp.fabric, back_image, 1);
      report["front_print_fraction"] = fp.print_fraction;
      report["front_fabric_colours"] = fp.fabric_colours;
      source = "mirrored front fabric (print removed)";
    } else {
      cv::flip(image, back_image, 1);
      source = "mirrored front (heuristic)";
    }
    cv::flip(mask, back_mask, 1);
    const ViewVisibility vis = visible_texels(mesh, g, back, back_mask, vo_input);
    const int added = back_project(vis, back_image, false, &colors, o.cosine_power);
    views.push_back({{"name", "back"},
                     {"source", source},
                     {"visible_texels", vis.texel.size()}, {"new_texels", added},
                     {"painted_fraction", painted_fraction()}});
  }
  report["time_input_views_s"] = seconds_since(t0);
  std::vector<char> from_image(n);
  for (std::size_t k = 0; k < n; ++k) from_image[k] = colors.painted(k);

  if (o.view_selection && o.max_views > 0 && n > 0) {
    ClassicalPainter classical;
    Painter* painter = extra.painter ? extra.painter : &classical;
    report["painter"] = painter->name();
    // Candidates: orbit cameras around the bounding-box centre, every 30 degrees of azimuth at two
    // elevations, framing the whole mesh.
    const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    const double radius_box = 0.5 * (hi - lo).norm();
    const double fov = 40.0;
    const double dist = 1.15 * radius_box / std::sin(0.5 * fov * M_PI / 180.0);
    std::vector<Camera> cands;
    std::vector<std::pair<double, double>> angles;
    for (double el : {20.0, -25.0})
      for (int a = 0; a < 12; ++a) {
        cands.push_back(orbit_camera(30.0 * a, el, dist, fov, o.view_size, o.view_size, centre));
        angles.emplace_back(30.0 * a, el);
      }
    std::vector<ViewVisibility> cvis(cands.size());
    parallel_for(cands.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) cvis[i] = visible_texels(mesh, g, cands[i], {}, vo);
    }, 1);
    std::vector<char> used(cands.size(), 0);
    const std::size_t min_new = std::max<std::size_t>(1, std::size_t(o.min_new_fraction * n));
    for (int v = 0; v < o.max_views; ++v) {
      std::size_t best = 0;
      int best_i = -1;
      for (std::size_t i = 0; i < cands.size(); ++i) {
        if (used[i]) continue;
        std::size_t c = 0;
        for (int k : cvis[i].texel) c += !colors.painted(k);
        if (c > best) {
          best = c;
          best_i = int(i);
        }
      }
      if (best_i < 0 || best < min_new) break;
      used[best_i] = 1;
      const Camera& cam = cands[best_i];
      cv::Mat atlas, painted;
      current_atlas(g, colors, 2, &atlas, &painted);
      const TexturedRender r = render_textured(mesh, atlas, cam, {0, 0, 0});
      ViewRequest req;
      req.render = r.color;
      req.mask = r.mask;
      req.depth = r.depth;
      req.camera = cam;
      req.index = v;
      req.prompt = fmt::format("{}, seen from azimuth {:.0f} deg, elevation {:.0f} deg", extra.prompt,
                               angles[best_i].first, angles[best_i].second);
      req.unpainted = cv::Mat::zeros(r.mask.size(), CV_8U);
      for (int y = 0; y < r.mask.rows; ++y)
        for (int x = 0; x < r.mask.cols; ++x) {
          if (!r.mask.at<uchar>(y, x)) continue;
          const cv::Vec2f uv = r.uv.at<cv::Vec2f>(y, x);
          const int tx = std::clamp(int(uv[0] * o.size), 0, o.size - 1);
          const int ty = std::clamp(int((1.0 - uv[1]) * o.size), 0, o.size - 1);
          if (!painted.at<uchar>(ty, tx)) req.unpainted.at<uchar>(y, x) = 255;
        }
      const cv::Mat result = painter->paint(req);
      if (result.size() != r.color.size() || result.type() != CV_8UC3)
        throw Error(fmt::format("painter {}: returned an image of the wrong size or type", painter->name()));
      const int added = back_project(cvis[best_i], result, true, &colors);
      views.push_back({{"name", fmt::format("view_{:02d}", v)}, {"source", painter->name()},
                       {"azimuth_deg", angles[best_i].first}, {"elevation_deg", angles[best_i].second},
                       {"unpainted_seen", best}, {"new_texels", added},
                       {"painted_fraction", painted_fraction()}});
    }
  }
  report["views"] = views;
  report["time_views_s"] = seconds_since(t0);

  // Harmonic fill of the rest, then padding.
  const double painted = painted_fraction();
  double fixed_fraction = 0;
  const std::vector<cv::Vec3d> vc = harmonic_vertex_colors(mesh, g, colors, &fixed_fraction);
  TextureResult res;
  res.texture = cv::Mat(o.size, o.size, CV_8UC3, o.gutter_color);
  res.source = cv::Mat::zeros(o.size, o.size, CV_8U);
  for (std::size_t k = 0; k < n; ++k) {
    const int t = g.texels[k];
    cv::Vec3d c;
    unsigned char src;
    if (colors.painted(k)) {
      c = colors.color(k);
      src = from_image[k] ? kTexelImage : kTexelPaintedView;
    } else {
      const int f = g.face[t];
      c = g.bary(k, 0) * vc[mesh.F(f, 0)] + g.bary(k, 1) * vc[mesh.F(f, 1)] +
          g.bary(k, 2) * vc[mesh.F(f, 2)];
      src = kTexelHarmonic;
    }
    res.texture.at<cv::Vec3b>(t / o.size, t % o.size) =
        cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                  cv::saturate_cast<uchar>(c[2]));
    res.source.at<uchar>(t / o.size, t % o.size) = src;
  }
  cv::Mat filled = res.source != 0;
  pad_atlas(&res.texture, &filled, o.padding);
  res.source.setTo(kTexelPadding, filled & (res.source == 0));
  report["painted_fraction"] = painted;
  report["harmonic_fill_fraction"] = 1.0 - painted;
  report["harmonic_fixed_vertex_fraction"] = fixed_fraction;
  report["time_total_s"] = seconds_since(t0);
  res.report = report;
  return res;
}

}  // namespace gg
