#include "gg/pipeline/generate.h"

#include <unistd.h>

#include <algorithm>
#include <system_error>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/process.h"
#include "gg/deform/deform.h"
#include "gg/eval/deform_report.h"
#include "gg/guide/inflate.h"
#include "gg/guide/load_image.h"
#include "gg/guide/mask_command.h"
#include "gg/guide/segment.h"
#include "gg/eval/silhouette.h"
#include "gg/io/gltf.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/pipeline/report_html.h"
#include "gg/io/obj.h"
#include "gg/pipeline/template_library.h"
#include "gg/render/pictures.h"
#include "gg/texture/estimate_texture.h"
#include "gg/texture/painter.h"
#include "gg/texture/textured_render.h"

namespace gg {
namespace fs = std::filesystem;

DeformConfig GenerateOptions::default_generate_config() {
  // Measured on the example pictures (docs/GENERATE.md): the silhouette term, and stronger
  // triangle and Laplacian terms, which keep triangles healthy when a template must grow (T-shirt
  // sleeves toward a long-sleeve picture) at a small cost in silhouette IoU.
  DeformConfig c;
  c.weights["sil"] = 2.0;
  c.weights["triag"] = 10.0;
  c.weights["lap"] = 5.0;
  return c;
}

namespace {

// A temporary directory beside `out`, removed unless released.
class StagingDir {
 public:
  explicit StagingDir(const fs::path& out) {
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    std::error_code ec;
    fs::create_directories(parent, ec);
    path_ = parent / fmt::format(".{}.partial-{}", out.filename().string(), long(getpid()));
    fs::remove_all(path_, ec);
    if (!fs::create_directory(path_, ec) || ec) {
      throw IoError(fmt::format("{}: cannot create output directory", out.string()));
    }
  }
  ~StagingDir() {
    if (!released_) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  const fs::path& path() const { return path_; }
  // Moves the staged files into `out` (created if needed; same-named entries are replaced).
  void commit(const fs::path& out) {
    std::error_code ec;
    if (!fs::exists(out)) {
      fs::rename(path_, out, ec);
      if (!ec) {
        released_ = true;
        return;
      }
    }
    fs::create_directories(out, ec);
    for (const auto& entry : fs::directory_iterator(path_)) {
      const fs::path dest = out / entry.path().filename();
      fs::remove_all(dest, ec);
      fs::rename(entry.path(), dest, ec);
      if (ec) throw IoError(fmt::format("{}: cannot write ({})", dest.string(), ec.message()));
    }
    fs::remove_all(path_, ec);
    released_ = true;
  }

 private:
  fs::path path_;
  bool released_ = false;
};

struct Box2 {
  double x0, y0, x1, y1;
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
};

Box2 xy_box(const MatX3d& V) {
  return {V.col(0).minCoeff(), V.col(1).minCoeff(), V.col(0).maxCoeff(), V.col(1).maxCoeff()};
}

// Places a guide made elsewhere in the image: its XY bounding box onto the mask's bounding box
// (scale from the longest sides, centres matched).
PixelFromXy fit_guide_to_mask(const TriMesh& guide, const cv::Mat& mask) {
  const cv::Rect r = cv::boundingRect(mask > 127);
  const Box2 b = xy_box(guide.V);
  const double s = std::max(r.width, r.height) / std::max(b.w(), b.h());
  const double cx = r.x + 0.5 * r.width, cy = r.y + 0.5 * r.height;
  const double gx = 0.5 * (b.x0 + b.x1), gy = 0.5 * (b.y0 + b.y1);
  return make_pixel_from_xy(s, cx - s * gx, cy + s * gy);
}

// Mean absolute error (RGB in [0, 1]) between the textured result rendered in the image's own
// camera and the image, over the pixels inside both the garment mask and the render.
double texture_reproduction_error(const TriMesh& garment, const cv::Mat& texture, const cv::Mat& image,
                                  const cv::Mat& mask, const PixelFromXy& A) {
  const double f = std::min(1.0, 512.0 / std::max(image.cols, image.rows));
  cv::Mat small, small_mask;
  cv::resize(image, small, cv::Size(), f, f, cv::INTER_AREA);
  cv::resize(mask, small_mask, small.size(), 0, 0, cv::INTER_NEAREST);
  const TexturedRender tr =
      render_textured(garment, texture, image_camera(scale_pixel_from_xy(A, f), small.cols, small.rows));
  cv::Mat inside = (small_mask > 127) & (tr.mask > 0);
  // Leave out a 2-pixel band at the outline, where a pixel mixes garment and background.
  cv::erode(inside, inside, cv::Mat(), cv::Point(-1, -1), 2);
  double sum = 0.0;
  long n = 0;
  for (int y = 0; y < small.rows; ++y) {
    for (int x = 0; x < small.cols; ++x) {
      if (!inside.at<unsigned char>(y, x)) continue;
      const cv::Vec3b a = tr.color.at<cv::Vec3b>(y, x), b = small.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) sum += std::abs(int(a[c]) - int(b[c])) / 255.0;
      n += 3;
    }
  }
  return n == 0 ? 1.0 : sum / double(n);
}

nlohmann::json matrix_json(const PixelFromXy& A) {
  return {{A(0, 0), A(0, 1), A(0, 2)}, {A(1, 0), A(1, 1), A(1, 2)}};
}

}  // namespace

nlohmann::json generate_garment(const GenerateOptions& o) {
  if (o.out.empty()) throw InvalidInputError("generate: --out is required");
  if (!o.guide.empty() && !o.guide_cmd.empty()) {
    throw InvalidInputError("generate: give either --guide or --guide-cmd, not both");
  }
  if (!o.mask.empty() && !o.mask_cmd.empty()) {
    throw InvalidInputError("generate: give either --mask or --mask-cmd, not both");
  }
  nlohmann::json report;
  std::vector<std::string> warnings;

  // Fractions of the whole run at which each stage starts (the deformation dominates).
  auto stage_started = [&](const char* stage, double fraction) {
    if (o.on_progress) o.on_progress({.stage = stage, .fraction = fraction});
  };
  // 1. Image and mask.
  stage_started("mask", 0.0);
  const GarmentImage image = load_garment_image(o.image);
  SegmentResult seg;
  if (!o.mask.empty()) {
    seg.mask = read_mask(o.mask, image.bgr.size());
    seg.method = "mask file";
    if (cv::countNonZero(seg.mask > 127) < 0.005 * double(seg.mask.total())) {
      throw InvalidInputError(fmt::format("{}: the mask covers less than 0.5% of the image", o.mask.string()));
    }
  } else if (!o.mask_cmd.empty()) {
    seg = run_mask_command(o.mask_cmd, o.image, image.bgr.size(), o.mask_timeout_s);
  } else {
    seg = segment_garment(image, {.sketch = o.sketch});
  }
  for (const auto& w : seg.warnings) warnings.push_back(w);
  info("generate: mask by {} ({} x {} px, confidence {:.2f})", seg.method, seg.mask.cols,
       seg.mask.rows, seg.confidence);

  // 2. Template.
  stage_started("template", 0.04);
  TriMesh templ;
  std::string template_name = o.template_spec;
  if (o.template_spec == "auto") {
    const auto ranking = rank_builtin_templates(seg.mask);
    template_name = ranking.front().first;
    nlohmann::json r = nlohmann::json::array();
    for (const auto& [name, iou] : ranking) r.push_back({{"template", name}, {"silhouette_iou", iou}});
    report["template_ranking"] = r;
    info("generate: template '{}' chosen (front silhouette IoU {:.3f})", template_name,
         ranking.front().second);
    templ = builtin_template(template_name);
  } else {
    templ = load_template(o.template_spec);
  }
  const Eigen::RowVector3d ext = templ.V.colwise().maxCoeff() - templ.V.colwise().minCoeff();
  const double template_depth_to_width = ext.z() / std::max(ext.x(), 1e-12);

  StagingDir stage(o.out);

  // 3. Guide mesh.
  stage_started("guide", 0.08);
  TriMesh guide;
  PixelFromXy A;
  std::string guide_source;
  if (!o.guide.empty() || !o.guide_cmd.empty()) {
    if (!o.guide.empty()) {
      guide = read_mesh(o.guide);
      guide_source = "file " + o.guide.string();
    } else {
      const fs::path mask_file = stage.path() / "mask.png";
      write_png(seg.mask, mask_file);
      const fs::path out_file = stage.path() / "guide_external.obj";
      const auto argv = substitute_placeholders(
          split_command(o.guide_cmd),
          {{"image", o.image.string()}, {"mask", mask_file.string()}, {"out", out_file.string()}});
      info("generate: running guide program '{}'", argv.front());
      run_process_checked(argv, o.guide_timeout_s, "--guide-cmd");
      if (!fs::exists(out_file)) {
        throw InvalidInputError(fmt::format("--guide-cmd: '{}' exited without writing {}",
                                            argv.front(), out_file.string()));
      }
      guide = read_mesh(out_file);
      fs::remove(out_file);
      guide_source = "command " + argv.front();
    }
    A = fit_guide_to_mask(guide, seg.mask);
  } else {
    InflateOptions io;
    io.depth_to_width = o.guide_thickness > 0 ? o.guide_thickness : template_depth_to_width;
    InflateResult inflated = inflate_mask(seg.mask, io);
    guide = std::move(inflated.mesh);
    A = inflated.pixel_from_xy;
    guide_source = fmt::format("silhouette inflation (depth/width {:.3f})", io.depth_to_width);
  }
  {
    const Box2 gb = xy_box(guide.V);
    const double guide_aspect = gb.h() / std::max(gb.w(), 1e-12);
    const double templ_aspect = ext.y() / std::max(ext.x(), 1e-12);
    if (guide_aspect > 2.0 * templ_aspect || guide_aspect < 0.5 * templ_aspect) {
      warnings.push_back(fmt::format(
          "the guide's height/width ({:.2f}) contradicts the template's ({:.2f}); the template may "
          "not suit this garment",
          guide_aspect, templ_aspect));
    }
  }

  // 4. Deform, with the silhouette in the image's camera at a working resolution.
  ImageFit fit;
  const double f = std::min(1.0, double(o.silhouette_side) / std::max(seg.mask.cols, seg.mask.rows));
  cv::resize(seg.mask, fit.mask, cv::Size(), f, f, cv::INTER_AREA);
  fit.pixel_from_xy = scale_pixel_from_xy(A, f);
  stage_started("deform", 0.12);
  IterationCallback on_iteration;
  if (o.on_progress) {
    on_iteration = [&](const IterationLog& log, const MatX3d& V, const MatX3i& F) {
      const int n = std::max(1, o.deform.iterations);
      o.on_progress({.stage = "deform",
                     .fraction = 0.12 + 0.73 * double(log.iteration + 1) / n,
                     .iteration = log.iteration + 1,
                     .iterations = n,
                     .log = &log,
                     .V = &V,
                     .F = &F});
    };
  }
  const DeformResult r = deform_to_guide(templ, guide, o.deform, fit, {}, on_iteration);

  // 5. Export into the staging directory, then move it into place.
  nlohmann::json extra;
  extra["image_file"] = o.image.string();
  extra["image_size"] = {image.bgr.cols, image.bgr.rows};
  extra["image_camera"]["pixel_from_xy"] = matrix_json(A);
  extra["image_camera"]["convention"] =
      "pixel (origin top-left, y down) = pixel_from_xy * (x, y, 1) of a result vertex";
  extra["mask_method"] = seg.method;
  extra["mask_confidence"] = seg.confidence;
  for (const auto& c : seg.candidates) {
    extra["mask_candidates"].push_back({{"name", c.name},
                                        {"score", c.score},
                                        {"compactness", c.compactness},
                                        {"edge_support", c.edge_support}});
  }
  extra["template"] = template_name;
  extra["guide"] = guide_source;
  extra["warnings"] = warnings;
  for (const auto& [k, v] : report.items()) extra[k] = v;
  write_deform_outputs(stage.path(), templ, guide, r, o.deform, extra);
  write_png(seg.mask, stage.path() / "mask.png");
  write_mesh(guide, stage.path() / "guide.obj");
  TriMesh garment = templ;
  garment.V = r.V;
  // How well the result matches the picture, measured the way a user would: the result drawn into
  // the image through pixel_from_xy against the garment mask.
  nlohmann::json fit_report;
  {
    const cv::Mat placed = silhouette_in_image(garment.V, garment.F, A, seg.mask.cols, seg.mask.rows);
    fit_report["silhouette_iou"] = mask_iou(placed, seg.mask > 127);
  }
  if (o.texture_size > 0 && garment.has_uvs()) {
    stage_started("texture", 0.85);
    TextureInputs ti;
    if (!o.back_image.empty()) {
      GarmentImage back = load_garment_image(o.back_image);
      if (back.bgr.size() != image.bgr.size()) cv::resize(back.bgr, back.bgr, image.bgr.size(), 0, 0, cv::INTER_AREA);
      ti.back_image = back.bgr;
    }
    std::unique_ptr<Painter> painter;
    if (!o.painter_cmd.empty()) {
      painter = std::make_unique<CommandPainter>(o.painter_cmd, stage.path() / "painter");
      ti.painter = painter.get();
    }
    ti.prompt = o.prompt;
    TextureOptions to;
    to.size = o.texture_size;
    const TextureResult tex = estimate_texture(garment, image.bgr, seg.mask, A, ti, to);
    write_png(tex.texture, stage.path() / "texture.png");
    ObjWriteOptions obj;
    obj.texture_path = stage.path() / "texture.png";
    write_obj(garment, stage.path() / "garment.obj", obj);
    GlbWriteOptions glb;
    glb.texture = tex.texture;
    write_glb(garment, stage.path() / "garment.glb", glb);
    const std::vector<cv::Mat> views = render_textured_turntable(garment, tex.texture, 4, 384);
    write_png(make_contact_sheet(views, {"front", "90 deg", "back", "270 deg"}, 4),
              stage.path() / "renders" / "textured.png");
    extra["texture"] = tex.report;
    fit_report["texture_mae"] = texture_reproduction_error(garment, tex.texture, image.bgr, seg.mask, A);
  } else {
    write_glb(garment, stage.path() / "garment.glb");
  }
  stage_started("export", 0.95);
  {
    // The report on disk gets the sections computed after the deformation outputs.
    nlohmann::json j = nlohmann::json::parse(read_text_file(stage.path() / "report.json"));
    if (extra.contains("texture")) j["texture"] = extra["texture"];
    j["fit"] = fit_report;
    write_text_file(stage.path() / "report.json", j.dump(2) + "\n");
  }
  {
    cv::Mat small;
    const double g = std::min(1.0, 512.0 / std::max(image.bgr.cols, image.bgr.rows));
    cv::resize(image.bgr, small, cv::Size(), g, g, cv::INTER_AREA);
    write_png(small, stage.path() / "input.png");
  }
  const nlohmann::json written =
      nlohmann::json::parse(read_text_file(stage.path() / "report.json"));
  write_text_file(stage.path() / "report.html", report_html(written));
  stage.commit(o.out);
  stage_started("done", 1.0);
  for (const auto& w : warnings) warn("{}", w);
  return written;
}

}  // namespace gg
