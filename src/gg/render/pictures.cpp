#include "gg/render/pictures.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/geometry/align.h"
#include "gg/mesh/quality.h"
#include "gg/render/mesh_renderer.h"

namespace gg {

cv::Mat render_picture(const Eigen::Ref<const MatX3d>& V_in, const Eigen::Ref<const MatX3i>& F,
                       const Camera& camera, const PictureOptions& o) {
  const MatX3d V = o.normalize ? unit_box_frame(V_in).to_frame(V_in) : MatX3d(V_in);
  MeshRenderer renderer(F);
  RenderOptions ro;
  ro.background = 0.0;          // shade premultiplied by coverage; composited below
  ro.shading = {0.15, 0.75};    // brightest at 0.9 so the mesh stands out on white
  const std::vector<double>& img = renderer.forward(V, camera, ro);
  const RasterOutput& rast = renderer.raster();
  const int W = camera.width, H = camera.height;
  cv::Mat out(H, W, CV_8UC3);

  Eigen::VectorXd quality;
  if (o.wireframe) quality = triangle_min_angles(V, F);
  const MatX4d& clip = renderer.clip();
  parallel_for(H, [&](std::size_t b, std::size_t e) {
    for (int y = int(b); y < int(e); ++y) {
      for (int x = 0; x < W; ++x) {
        const std::size_t p = std::size_t(y) * W + x;
        const double a = img[2 * p + 1];
        const double g = std::clamp(img[2 * p] + (1.0 - a) * o.background, 0.0, 1.0);
        Eigen::Vector3d bgr(g, g, g);
        const int f = rast.tri[p];
        if (o.wireframe && f >= 0) {
          // Distance in pixels from the pixel centre to the nearest edge of its triangle.
          Eigen::Vector2d s[3];
          for (int k = 0; k < 3; ++k) {
            const auto c = clip.row(F(f, k));
            s[k] = {(c[0] / c[3] + 1.0) * 0.5 * W, (1.0 - c[1] / c[3]) * 0.5 * H};
          }
          const Eigen::Vector2d q(x + 0.5, y + 0.5);
          double d = 1e30;
          for (int k = 0; k < 3; ++k) {
            const Eigen::Vector2d e0 = s[(k + 1) % 3] - s[k];
            const double len = e0.norm();
            if (len > 0) {
              const Eigen::Vector2d r = q - s[k];
              d = std::min(d, std::abs(e0.x() * r.y() - e0.y() * r.x()) / len);
            }
          }
          const double cover = std::clamp(o.wire_width_px + 0.5 - d, 0.0, 1.0);
          if (cover > 0.0) {
            const double t = std::clamp((quality[f] - o.bad_angle_deg) /
                                            std::max(1e-9, o.good_angle_deg - o.bad_angle_deg),
                                        0.0, 1.0);
            const Eigen::Vector3d wire(0.1, 0.75 * t + 0.1, 0.85 * (1.0 - t) + 0.1);  // BGR
            bgr = (1.0 - cover) * bgr + cover * wire;
          }
        }
        out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(bgr[0] * 255.0 + 0.5),
                                            cv::saturate_cast<uchar>(bgr[1] * 255.0 + 0.5),
                                            cv::saturate_cast<uchar>(bgr[2] * 255.0 + 0.5));
      }
    }
  }, 8);
  return out;
}

std::vector<cv::Mat> render_turntable(const Eigen::Ref<const MatX3d>& V,
                                      const Eigen::Ref<const MatX3i>& F, int views,
                                      const PictureOptions& o) {
  if (views < 1) throw InvalidInputError("render_turntable: need at least one view");
  if (o.size < 8 || o.size > 8192) throw InvalidInputError("render_turntable: size must be in [8, 8192]");
  TurntableOptions t;
  t.elevation_deg = o.elevation_deg;
  t.width = t.height = o.size;
  std::vector<cv::Mat> pics;
  PictureOptions po = o;
  const MatX3d Vn = o.normalize ? unit_box_frame(V).to_frame(V) : MatX3d(V);
  po.normalize = false;
  for (const Camera& c : turntable_cameras(views, t)) pics.push_back(render_picture(Vn, F, c, po));
  return pics;
}

cv::Mat make_contact_sheet(const std::vector<cv::Mat>& images,
                           const std::vector<std::string>& labels, int columns) {
  if (images.empty()) throw InvalidInputError("make_contact_sheet: no images");
  const int w = images[0].cols, h = images[0].rows;
  for (const cv::Mat& m : images)
    if (m.cols != w || m.rows != h || m.type() != CV_8UC3)
      throw InvalidInputError("make_contact_sheet: images must share one size and be 8-bit BGR");
  const int n = int(images.size());
  const int cols = columns > 0 ? columns : int(std::ceil(std::sqrt(double(n))));
  const int rows = (n + cols - 1) / cols;
  const int label_h = std::max(16, h / 12);
  cv::Mat sheet(rows * (h + label_h), cols * w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double scale = label_h / 40.0;
  for (int i = 0; i < n; ++i) {
    const int r = i / cols, c = i % cols;
    images[i].copyTo(sheet(cv::Rect(c * w, r * (h + label_h), w, h)));
    if (i < int(labels.size())) {
      // Shrink a label that would run into the next cell.
      int baseline = 0;
      const double text_w = cv::getTextSize(labels[i], cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
      const double fit = std::min(scale, scale * (w - 8) / std::max(text_w, 1.0));
      cv::putText(sheet, labels[i], cv::Point(c * w + 4, r * (h + label_h) + h + int(label_h * 0.75)),
                  cv::FONT_HERSHEY_SIMPLEX, fit, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
  }
  return sheet;
}

}  // namespace gg
