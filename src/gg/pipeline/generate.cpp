#include "gg/pipeline/generate.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <system_error>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/process.h"
#include "gg/core/staging_dir.h"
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

// The pipeline, writing every output into the staging folder.
nlohmann::json generate_into(const GenerateOptions& o, StagingDir& stage) {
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
  check_has_shape(templ, o.template_spec);
  int texture_size = o.texture_size;
  if (!templ.has_uvs()) {
    if (texture_size > 0) {
      throw InvalidInputError(fmt::format(
          "{}: the template has no UVs, so no texture can be made; give --texture-size 0 or a template with UVs",
          o.template_spec));
    }
    if (texture_size < 0) warnings.push_back("the template has no UVs: no texture was made");
    texture_size = 0;
  } else if (texture_size < 0) {
    texture_size = 1024;
  }
  const Eigen::RowVector3d ext = templ.V.colwise().maxCoeff() - templ.V.colwise().minCoeff();
  const double template_depth_to_width = ext.z() / std::max(ext.x(), 1e-12);

  // 3. Guide mesh.
  stage_started("guide", 0.08);
  TriMesh guide;
  PixelFromXy A;
  std::string guide_source;
  if (!o.guide.empty() || !o.guide_cmd.empty()) {
    if (!o.guide.empty()) {
      guide = read_mesh(o.guide);
      check_has_shape(guide, o.guide.string());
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
        throw InvalidInputError(
            fmt::format("--guide-cmd: '{}' exited with 0 without writing its mesh ({{out}})", argv.front()));
      }
      try {
        guide = read_mesh(out_file);
        check_has_shape(guide, out_file.string());
      } catch (const InvalidInputError& e) {
        // Name the program, not the scratch file it wrote.
        std::string m = e.what();
        const std::string f = out_file.string();
        if (m.rfind(f, 0) == 0) m = fmt::format("--guide-cmd: the mesh '{}' wrote", argv.front()) + m.substr(f.size());
        throw InvalidInputError(m);
      }
      fs::remove(out_file);
      guide_source = "command " + argv.front();
    }
    A = fit_guide_to_mask(guide, seg.mask);
  } else {
    InflateOptions io;
    io.depth_to_width = o.guide_thickness > 0 ? o.guide_thickness : template_depth_to_width;
    InflateResult inflated = with_source(o.image.string(), [&] { return inflate_mask(seg.mask, io); });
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
  const DeformResult r = with_source(o.template_spec, [&] {
    DeformResult d = deform_to_guide(templ, guide, o.deform, fit, on_iteration);
    require_numerical_success(d);
    return d;
  });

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
  if (texture_size > 0) {
    stage_started("texture", 0.85);
    TextureInputs ti;
    if (!o.back_image.empty()) {
      GarmentImage back = load_garment_image(o.back_image);
      if (back.bgr.size() != image.bgr.size()) cv::resize(back.bgr, back.bgr, image.bgr.size(), 0, 0, cv::INTER_AREA);
      ti.back_image = back.bgr;
    }
    std::unique_ptr<Painter> painter;
    if (!o.painter_cmd.empty()) {
      painter = std::make_unique<CommandPainter>(o.painter_cmd, stage.path() / "painter", o.painter_timeout_s);
      ti.painter = painter.get();
    }
    ti.prompt = o.prompt;
    TextureOptions to;
    to.size = texture_size;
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
  stage.publish();
  stage_started("done", 1.0);
  for (const auto& w : warnings) warn("{}", w);
  return written;
}

// Everything about the options that can be known without reading an input: impossible values are
// usage errors, missing input files bad input, all before any work starts.
void check_options(const GenerateOptions& o) {
  if (o.out.empty()) throw UsageError("--out: the output directory name is empty");
  if (!o.guide.empty() && !o.guide_cmd.empty()) {
    throw UsageError("generate: give either --guide or --guide-cmd, not both");
  }
  if (!o.mask.empty() && !o.mask_cmd.empty()) {
    throw UsageError("generate: give either --mask or --mask-cmd, not both");
  }
  const auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0.0) throw UsageError(fmt::format("{}: must be a finite number > 0, got {}", name, v));
  };
  positive(o.guide_timeout_s, "--guide-timeout");
  positive(o.mask_timeout_s, "--mask-timeout");
  positive(o.painter_timeout_s, "--painter-timeout");
  if (o.guide_thickness != 0.0) positive(o.guide_thickness, "--guide-thickness");
  if (o.texture_size != -1 && o.texture_size != 0 &&
      (o.texture_size < kMinTextureSize || o.texture_size > kMaxTextureSize)) {
    throw UsageError(fmt::format("--texture-size: must be 0 (no texture) or {}..{}, got {}", kMinTextureSize,
                                 kMaxTextureSize, o.texture_size));
  }
  const auto command = [](const std::string& cmd, const char* name, std::map<std::string, std::string> keys) {
    if (cmd.empty()) return;
    try {
      substitute_placeholders(split_command(cmd), keys);
    } catch (const InvalidInputError& e) {
      throw UsageError(fmt::format("{}: {}", name, e.what()));
    }
  };
  command(o.guide_cmd, "--guide-cmd", {{"image", ""}, {"mask", ""}, {"out", ""}});
  command(o.mask_cmd, "--mask-cmd", {{"image", ""}, {"out", ""}});
  command(o.painter_cmd, "--painter-cmd", {{"render", ""}, {"mask", ""}, {"depth", ""}, {"out", ""}, {"prompt", ""}});
  for (const fs::path& f : {o.image, o.mask, o.guide, o.back_image}) {
    std::error_code ec;
    if (!f.empty() && !fs::exists(f, ec)) throw IoError(fmt::format("{}: no such file", f.string()));
  }
}

}  // namespace

nlohmann::json generate_garment(const GenerateOptions& o) {
  check_options(o);
  // Taken before any work: a foreign --out or a concurrent run is refused at once.
  StagingDir stage(o.out);
  return stage.run([&] { return generate_into(o, stage); });
}

}  // namespace gg
