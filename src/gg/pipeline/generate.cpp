#include "gg/pipeline/generate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <system_error>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/parallel.h"
#include "gg/core/process.h"
#include "gg/core/staging_dir.h"
#include "gg/deform/deform.h"
#include "gg/eval/silhouette.h"
#include "gg/guide/fit_mesh_to_mask.h"
#include "gg/guide/inflate.h"
#include "gg/guide/load_image.h"
#include "gg/guide/mask_command.h"
#include "gg/guide/segment.h"
#include "gg/io/gltf.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/io/obj.h"
#include "gg/pipeline/deform_outputs.h"
#include "gg/pipeline/garment_files.h"
#include "gg/pipeline/plugin_commands.h"
#include "gg/pipeline/body_drape.h"
#include "gg/pipeline/report_json.h"
#include "gg/pipeline/report_html.h"
#include "gg/pipeline/template_library.h"
#include "gg/render/pictures.h"
#include "gg/texture/enhance_texture.h"
#include "gg/texture/estimate_texture.h"
#include "gg/texture/painter.h"
#include "gg/texture/textured_render.h"

namespace gg {
namespace fs = std::filesystem;

DeformConfig GenerateOptions::default_generate_config() {
  // Measured on the example pictures (docs/GENERATE.md): the silhouette term, and stronger
  // triangle and Laplacian terms, which keep triangles healthy when a template must grow (T-shirt
  // sleeves toward a long-sleeve picture) at a small cost in silhouette IoU; lap 7.5 rather than 5
  // since the silhouette weight doubles in the final phase (5 folded more edges on that picture).
  DeformConfig c;
  c.weights["sil"] = 2.0;
  c.weights["triag"] = 10.0;
  c.weights["lap"] = 7.5;
  // Once the run has converged at full weight the silhouette weight doubles instead of the Chamfer
  // weights falling, the result is the average of the final phase's iterates and the polish mends
  // triangles up to the template's own 1st-percentile angle (docs/DEFORM.md, "The final phase";
  // docs/PERFORMANCE.md, sixth round): higher silhouette IoU, lower Chamfer, better angles.
  // Over 100 iterations the silhouette weight doubles and the opening weight grows tenfold (with
  // the silhouette pull up, the long-sleeve picture pinched its neck to 0.90 of its shape ratio).
  c.cd_decay_final = 1.0;
  c.cd_decay_length = 100;
  c.final_weights = {{"sil", 2.0}, {"open", 10.0}};
  c.average_iterations = 25;
  c.polish_max_angle = 40.0;
  // Stop when converged (docs/PERFORMANCE.md, "generate end to end"): --iterations is the upper bound.
  c.stop_window = 50;
  // With the stop on, coarse_view_size (128^2 views until the first convergence) applies. The
  // guide's samples are drawn once (the garment's stay fresh every iteration: holding them for
  // 10 cost IoU), except on templates with more vertices than guide samples, where fresh guide
  // samples fit better: 43K-face T-shirt IoU 0.971 against 0.957 (docs/PERFORMANCE.md, third round).
  c.guide_resample_every = -1;
  return c;
}

namespace {

using StageClock = std::chrono::steady_clock;
double seconds_since(StageClock::time_point t0) {
  return std::chrono::duration<double>(StageClock::now() - t0).count();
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


double aspect(const MatX3d& V) {
  const Eigen::RowVector3d ext = V.colwise().maxCoeff() - V.colwise().minCoeff();
  return ext.y() / std::max(ext.x(), 1e-12);
}

}  // namespace

MaskStage garment_mask(const GenerateOptions& o, const GarmentImage& image) {
  MaskStage m;
  if (!o.mask.empty()) {
    m.mask = read_mask(o.mask, image.bgr.size());
    m.method = "mask file";
    if (cv::countNonZero(m.mask > 127) < 0.005 * double(m.mask.total())) {
      throw InvalidInputError(fmt::format("{}: the mask covers less than 0.5% of the image", o.mask.string()));
    }
  } else {
    SegmentResult seg = !o.mask_cmd.empty()
                            ? run_mask_command(o.mask_cmd, o.image, image.bgr.size(), o.mask_timeout_s)
                            : segment_garment(image, {.sketch = o.sketch});
    m.mask = std::move(seg.mask);
    m.method = std::move(seg.method);
    m.warnings = std::move(seg.warnings);
    m.confidence = seg.confidence;
    m.key_threshold = seg.key_threshold;
    for (const auto& c : seg.candidates) {
      m.candidates.push_back({{"name", c.name},
                              {"score", c.score},
                              {"compactness", c.compactness},
                              {"edge_support", c.edge_support}});
    }
  }
  info("generate: mask by {} ({} x {} px, confidence {:.2f})", m.method, m.mask.cols, m.mask.rows, m.confidence);
  return m;
}

TemplateStage choose_template(const GenerateOptions& o, const cv::Mat& mask) {
  TemplateStage t;
  t.name = o.template_spec;
  if (o.template_spec == "auto") {
    const auto ranking = rank_library_templates(mask);
    t.name = ranking.front().name;
    t.ranking = nlohmann::json::array();
    for (const TemplateMatch& m : ranking)
      t.ranking.push_back({{"template", m.name}, {"score", m.score}, {"parameters", m.parameters}});
    info("generate: template '{}' chosen (shape score {:.3f}; runner-up '{}' {:.3f})", t.name, ranking[0].score,
         ranking[1].name, ranking[1].score);
    t.mesh = templates::make_garment(*templates::find_garment(t.name), ranking.front().parameters).mesh;
  } else {
    t.mesh = load_template(o.template_spec);
  }
  return t;
}

GuideStage make_guide(const GenerateOptions& o, const cv::Mat& mask, const TriMesh& templ,
                      const fs::path& scratch) {
  GuideStage g;
  if (!o.guide.empty()) {
    g.mesh = read_mesh(o.guide);
    check_has_shape(g.mesh, o.guide.string());
    g.source = "file " + o.guide.string();
    g.pixel_from_xy = fit_mesh_to_mask(g.mesh.V, mask);
  } else if (!o.guide_cmd.empty()) {
    const fs::path mask_file = scratch / "mask.png";
    write_png(mask, mask_file);
    const fs::path out_file = scratch / "guide_external.obj";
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
      g.mesh = read_mesh(out_file);
      check_has_shape(g.mesh, out_file.string());
    } catch (const InvalidInputError& e) {
      // Name the program, not the scratch file it wrote.
      std::string m = e.what();
      const std::string f = out_file.string();
      if (m.rfind(f, 0) == 0) m = fmt::format("--guide-cmd: the mesh '{}' wrote", argv.front()) + m.substr(f.size());
      throw InvalidInputError(m);
    }
    g.source = "command " + argv.front();
    g.pixel_from_xy = fit_mesh_to_mask(g.mesh.V, mask);
  } else {
    const Eigen::RowVector3d ext = templ.V.colwise().maxCoeff() - templ.V.colwise().minCoeff();
    InflateOptions io;
    io.depth_to_width = o.guide_thickness > 0 ? o.guide_thickness : ext.z() / std::max(ext.x(), 1e-12);
    InflateResult inflated = with_source(o.image.string(), [&] { return inflate_mask(mask, io); });
    g.mesh = std::move(inflated.mesh);
    g.pixel_from_xy = inflated.pixel_from_xy;
    g.source = fmt::format("silhouette inflation (depth/width {:.3f})", io.depth_to_width);
  }
  const double guide_aspect = aspect(g.mesh.V), templ_aspect = aspect(templ.V);
  if (guide_aspect > 2.0 * templ_aspect || guide_aspect < 0.5 * templ_aspect) {
    g.warnings.push_back(fmt::format(
        "the guide's height/width ({:.2f}) contradicts the template's ({:.2f}); the template may "
        "not suit this garment",
        guide_aspect, templ_aspect));
  }
  return g;
}

DeformStage deform_garment(const GenerateOptions& o, const TriMesh& templ, const cv::Mat& mask,
                           const GuideStage& guide) {
  ImageFit fit;
  const double f = std::min(1.0, double(o.silhouette_side) / std::max(mask.cols, mask.rows));
  cv::resize(mask, fit.mask, cv::Size(), f, f, cv::INTER_AREA);
  fit.pixel_from_xy = scale_pixel_from_xy(guide.pixel_from_xy, f);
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
  DeformStage d;
  d.result = with_source(o.template_spec, [&] {
    DeformResult r = deform_to_guide(templ, guide.mesh, o.deform, fit, on_iteration, o.extra_terms);
    require_numerical_success(r);
    return r;
  });
  d.garment = templ;
  d.garment.V = d.result.V;
  return d;
}

std::optional<TextureResult> texture_garment(const GenerateOptions& o, const TriMesh& garment,
                                             const GarmentImage& image, const cv::Mat& mask,
                                             const PixelFromXy& A, const fs::path& scratch,
                                             nlohmann::json* enhance_report) {
  if (o.texture_size <= 0 || !garment.has_uvs()) return std::nullopt;
  TextureInputs ti;
  if (!o.back_image.empty()) {
    GarmentImage back = load_garment_image(o.back_image);
    if (back.bgr.size() != image.bgr.size()) cv::resize(back.bgr, back.bgr, image.bgr.size(), 0, 0, cv::INTER_AREA);
    ti.back_image = back.bgr;
  }
  std::unique_ptr<Painter> painter;
  if (!o.painter_cmd.empty()) {
    painter = std::make_unique<CommandPainter>(o.painter_cmd, scratch / "painter", o.painter_timeout_s);
    ti.painter = painter.get();
  }
  ti.prompt = o.prompt.empty() ? "a garment" : o.prompt;
  TextureOptions to;
  to.size = o.texture_size;
  TextureResult t = estimate_texture(garment, image.bgr, mask, A, ti, to);
  if (!o.enhance_cmd.empty()) {
    CommandPainter enhancer(o.enhance_cmd, scratch / "enhance", o.enhance_timeout_s, "--enhance-cmd");
    EnhanceOptions eo;
    eo.views = o.enhance_views;
    eo.padding = to.padding;
    nlohmann::json r = enhance_texture(garment, &t.texture, enhancer, ti.prompt, eo);
    t.report["enhance"] = r;
    if (enhance_report) *enhance_report = r;
  }
  return t;
}

GenerateResult run_generate(const GenerateOptions& o, const fs::path& scratch) {
  // Fractions of the whole run at which each stage starts (the deformation dominates).
  auto stage_started = [&](const char* stage, double fraction) {
    if (o.on_progress) o.on_progress({.stage = stage, .fraction = fraction});
  };
  GenerateResult g;
  auto t0 = StageClock::now();
  // Wall seconds of the stage that ran since the last call, under `name`.
  auto lap = [&](const char* name) {
    g.stage_seconds[name] = seconds_since(t0);
    t0 = StageClock::now();
  };
  stage_started("mask", 0.0);
  GenerateOptions resolved = o;
  if (!o.image_cmd.empty()) {
    resolved.image = run_image_command(o.image_cmd, o.prompt, scratch, o.image_timeout_s);
    g.image_command = split_command(o.image_cmd).front();
  }
  g.image = load_garment_image(resolved.image);
  g.mask = garment_mask(resolved, g.image);
  lap("segmentation");
  stage_started("template", 0.04);
  g.templ = choose_template(resolved, g.mask.mask);
  check_has_shape(g.templ.mesh, o.template_spec);
  // --texture-size: -1 (not given) is 1024 when the template has UVs, else no texture with a
  // warning; an explicit size for a template without UVs is refused.
  if (!g.templ.mesh.has_uvs()) {
    if (o.texture_size > 0) {
      throw InvalidInputError(fmt::format(
          "{}: the template has no UVs, so no texture can be made; give --texture-size 0 or a template with UVs",
          o.template_spec));
    }
    if (!o.enhance_cmd.empty() || !o.caption_cmd.empty()) {
      throw InvalidInputError(fmt::format(
          "{}: the template has no UVs, so there is no texture for --enhance-cmd / --caption-cmd", o.template_spec));
    }
    if (o.texture_size < 0) g.warnings.push_back("the template has no UVs: no texture was made");
    resolved.texture_size = 0;
  } else if (o.texture_size < 0) {
    resolved.texture_size = 1024;
  }
  if (o.repack_uvs && !g.templ.mesh.has_uvs()) {
    throw InvalidInputError(fmt::format("{}: the template has no UVs for --repack-uvs to repack", o.template_spec));
  }
  lap("template");
  stage_started("guide", 0.08);
  g.guide = make_guide(resolved, g.mask.mask, g.templ.mesh, scratch);
  lap("guide");
  stage_started("deform", 0.12);
  g.deformation = deform_garment(resolved, g.templ.mesh, g.mask.mask, g.guide);
  lap("deformation");
  if (o.repack_uvs) {
    // On the deformed garment: the density is uniform on the result's surface.
    const TriMesh& d = g.deformation.garment;
    g.uv_packing = pack_uv_islands(d.V, d.F, d.UV, d.FUV,
                                   {.atlas_size = resolved.texture_size > 0 ? resolved.texture_size : 1024,
                                    .padding = o.repack_padding});
    g.deformation.garment.UV = g.uv_packing->UV;
    info("generate: UV islands repacked ({}; atlas coverage {:.1f}% -> {:.1f}%)", g.uv_packing->islands.size(),
         100.0 * g.uv_packing->coverage_before, 100.0 * g.uv_packing->coverage_after);
  }
  // The painter's prompt: --prompt, else the caption of the picture, else the default.
  if (!o.prompt.empty()) {
    g.prompt = o.prompt;
    g.prompt_source = "--prompt";
  } else if (!o.caption_cmd.empty()) {
    g.prompt = run_caption_command(o.caption_cmd, resolved.image, scratch, o.caption_timeout_s);
    g.prompt_source = "--caption-cmd " + split_command(o.caption_cmd).front();
    info("generate: caption \"{}\"", g.prompt);
  } else {
    g.prompt = "a garment";
    g.prompt_source = "default";
  }
  resolved.prompt = g.prompt;
  const TriMesh& garment = g.deformation.garment;
  const PixelFromXy& A = g.guide.pixel_from_xy;
  if (resolved.texture_size > 0) stage_started("texture", 0.85);
  g.texture = texture_garment(resolved, garment, g.image, g.mask.mask, A, scratch, &g.enhance);
  lap("texture");

  // Stage 6: metres and the placement convention; the image camera follows the garment.
  const Eigen::RowVector3d ext = g.templ.mesh.V.colwise().maxCoeff() - g.templ.mesh.V.colwise().minCoeff();
  g.template_unit = choose_unit(o.template_units, ext.maxCoeff(), "--template-units");
  if (!g.template_unit.plausible) {
    g.warnings.push_back(fmt::format("the template's size ({:.4g} file units) fits no length unit; metres assumed "
                                     "(give --template-units or --garment-height)", ext.maxCoeff()));
  }
  g.placement = metric_placement(g.templ.mesh.V, g.template_unit, g.guide.mesh.V, garment.V,
                                 {o.garment_height_m, o.garment_width_m});
  TriMesh placed_garment = garment;
  placed_garment.V = apply_placement(g.placement, garment.V);
  g.garment = prepare_export_mesh(placed_garment);
  g.pixel_from_xy = placed_pixel_from_xy(A, g.placement);
  lap("placement");

  // How well the result matches the picture, measured the way a user would: the placed (metric)
  // result drawn into the image through its pixel_from_xy against the garment mask, and the
  // textured render against the picture.
  const TriMesh& out = g.garment.mesh;
  const cv::Mat placed = silhouette_in_image(out.V, out.F, g.pixel_from_xy, g.mask.mask.cols, g.mask.mask.rows);
  g.fit["silhouette_iou"] = mask_iou(placed, g.mask.mask > 127);
  if (g.texture) {
    g.fit["texture_mae"] =
        texture_reproduction_error(out, g.texture->texture, g.image.bgr, g.mask.mask, g.pixel_from_xy);
  }
  lap("fit_measures");
  std::vector<std::string> w = g.mask.warnings;
  w.insert(w.end(), g.guide.warnings.begin(), g.guide.warnings.end());
  w.insert(w.end(), g.warnings.begin(), g.warnings.end());
  g.warnings = std::move(w);
  return g;
}

nlohmann::json generate_report(const GenerateOptions& o, const GenerateResult& g) {
  const TriMesh& out = g.garment.mesh;
  nlohmann::json j = report_header("generate");
  const nlohmann::json deformation = deform_report(g.templ.mesh, out, g.deformation.result, o.deform);
  for (const auto& [k, v] : deformation.items()) j[k] = v;
  if (g.image_command.empty()) {
    put_path(j, "image_file", o.image);
  } else {
    j["image_command"] = g.image_command;
  }
  j["prompt"] = g.prompt;
  j["prompt_source"] = g.prompt_source;
  j["image_size"] = {g.image.bgr.cols, g.image.bgr.rows};
  j["image_camera"]["pixel_from_xy"] = matrix_json(g.pixel_from_xy);
  j["image_camera"]["convention"] =
      "pixel (origin top-left, y down) = pixel_from_xy * (x, y, 1) of a result vertex (metres)";
  if (!o.mask.empty()) put_path(j, "mask_file", o.mask);
  j["mask_method"] = g.mask.method;
  j["mask_confidence"] = g.mask.confidence;
  if (!g.mask.candidates.is_null()) j["mask_candidates"] = g.mask.candidates;
  if (g.mask.key_threshold > 0.0) j["mask_key_threshold_delta_e"] = g.mask.key_threshold;
  j["template"] = g.templ.name;
  if (g.templ.ranking.is_null() && !is_builtin_template(o.template_spec)) put_path(j, "template_file", o.template_spec);
  if (!g.templ.ranking.is_null()) {
    j["template_ranking"] = g.templ.ranking;
    const auto& r = g.templ.ranking;
    j["template_choice"] = {{"template", r[0]["template"]}, {"score", r[0]["score"]}, {"parameters", r[0]["parameters"]},
                            {"runner_up", r[1]["template"]}, {"runner_up_score", r[1]["score"]}};
  }
  j["template_units"] = {{"unit", unit_name(g.template_unit.unit)},
                         {"inferred", g.template_unit.inferred},
                         {"plausible", g.template_unit.plausible}};
  if (!o.guide.empty()) put_path(j, "guide_file", o.guide);
  j["guide"] = g.guide.source;
  const Eigen::RowVector3d ext = out.V.colwise().maxCoeff() - out.V.colwise().minCoeff();
  j["garment"] = {{"height_m", ext.y()},
                  {"width_m", ext.x()},
                  {"depth_m", ext.z()},
                  {"scale_rule", g.placement.rule},
                  {"metres_per_guide_unit", g.placement.scale},
                  {"placement", kPlacementConvention},
                  {"welded_vertices", g.garment.welded_vertices},
                  {"openings", named_openings(g.garment)}};
  j["warnings"] = g.warnings;
  if (g.texture) {
    j["texture"] = g.texture->report;
    const nlohmann::json density = texel_density(out, g.texture->texture.cols);
    for (const auto& [k, v] : density.items()) j["texture"][k] = v;
  }
  if (g.uv_packing) {
    int rotated = 0;
    for (const PackedIsland& is : g.uv_packing->islands) rotated += is.rotated ? 1 : 0;
    j["uv_layout"] = {{"source", "repacked"},
                      {"islands", g.uv_packing->islands.size()},
                      {"rotated_islands", rotated},
                      {"padding_texels", o.repack_padding},
                      {"template_uv_coverage", g.uv_packing->coverage_before},
                      {"uv_coverage", g.uv_packing->coverage_after}};
  } else if (out.has_uvs()) {
    j["uv_layout"] = {{"source", "template"}};
  }
  j["fit"] = g.fit;
  j["stage_timings_s"] = g.stage_seconds;
  return j;
}

void write_generate_outputs(const fs::path& dir, const GenerateOptions& o, const GenerateResult& g,
                            nlohmann::json& report) {
  const auto t_export = StageClock::now();
  const TriMesh& garment = g.garment.mesh;
  fs::create_directories(dir / "renders");
  write_png(g.mask.mask, dir / "mask.png");
  TriMesh guide = g.guide.mesh;
  guide.V = apply_placement(g.placement, guide.V);
  write_mesh(guide, dir / "guide.obj");
  GarmentFiles files;
  files.formats = o.formats;
  files.mesh_extras = {{"garmentgen",
                        {{"version", GG_VERSION},
                         {"units", "m"},
                         {"placement", kPlacementConvention},
                         {"welded_vertices", g.garment.welded_vertices},
                         {"openings", report["garment"]["openings"]}}}};
  if (g.texture) files.texture = g.texture->texture;
  // The garment's files and the pictures of it are independent (different files, read-only
  // inputs): written concurrently.
  std::vector<std::string> written;
  parallel_invoke([&] { written = write_garment_files(dir, "garment", g.garment, files); },
                  [&] {
                    if (g.texture) {
                      const std::vector<cv::Mat> views = render_textured_turntable(garment, g.texture->texture, 4, 384);
                      write_png(make_contact_sheet(views, {"front", "90 deg", "back", "270 deg"}, 4),
                                dir / "renders" / "textured.png");
                    }
                    write_before_after_renders(dir / "renders", g.templ.mesh, guide, garment.V);
                  });
  write_text_file(dir / "loss.svg", loss_plot_svg(g.deformation.result.history));

  // input.png at the original resolution up to 2048 px on the longest side (else scaled, stated),
  // and the result over it: its outline and the textured render in the image's camera.
  ReportAssets assets;
  {
    const double s = std::min(1.0, 2048.0 / std::max(g.image.bgr.cols, g.image.bgr.rows));
    cv::Mat small = g.image.bgr;
    if (s < 1.0) cv::resize(g.image.bgr, small, cv::Size(), s, s, cv::INTER_AREA);
    write_png(small, dir / "input.png");
    assets.input_width = small.cols;
    assets.input_height = small.rows;
    assets.input_scale = s;
    const PixelFromXy As = scale_pixel_from_xy(g.pixel_from_xy, s);
    const cv::Mat sil = silhouette_in_image(garment.V, garment.F, As, small.cols, small.rows);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(sil.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    for (const auto& c : contours) {
      std::string pts;
      for (const cv::Point& q : c) pts += fmt::format("{}{},{}", pts.empty() ? "" : " ", q.x, q.y);
      assets.outlines.push_back(pts);
    }
    if (g.texture) {
      const TexturedRender tr = render_textured(garment, g.texture->texture, image_camera(As, small.cols, small.rows));
      cv::Mat bgra;
      cv::cvtColor(tr.color, bgra, cv::COLOR_BGR2BGRA);
      std::vector<cv::Mat> ch;
      cv::split(bgra, ch);
      ch[3] = tr.mask;
      cv::merge(ch, bgra);
      write_png(bgra, dir / "renders" / "overlay.png");
      assets.overlay = true;
    }
  }
  double body_seconds = 0.0;
  if (!o.body.empty()) {
    const auto t_body = StageClock::now();
    DrapeOptions d;
    d.body = o.body;
    d.frames = o.drape_frames;
    d.substeps = o.drape_substeps;
    report["body"] = fit_and_drape(garment, dir, d);
    body_seconds = seconds_since(t_body);
    written.insert(written.end(), {"draped.obj", "body.obj"});
  }
  written.insert(written.end(), {"mask.png", "guide.obj", "input.png", "loss.svg", "renders/", "report.json", "report.html"});
  report["files"] = written;
  if (std::find(o.formats.begin(), o.formats.end(), "glb") != o.formats.end()) {
    assets.glb = read_text_file(dir / "garment.glb");
  } else {
    // The 3D view needs a GLB even when none is asked for as a file.
    GlbWriteOptions go = garment_glb_options(g.garment, files);
    write_glb(garment, dir / ".view.glb", go);
    assets.glb = read_text_file(dir / ".view.glb");
    fs::remove(dir / ".view.glb");
  }
  // Export: every file but report.json and report.html, which carry this number; "body" when
  // asked for is a stage of its own.
  report["stage_timings_s"]["export"] = seconds_since(t_export) - body_seconds;
  if (!o.body.empty()) report["stage_timings_s"]["body"] = body_seconds;
  write_text_file(dir / "report.json", report.dump(2) + "\n");
  write_text_file(dir / "report.html", report_html(report, assets));
}

namespace {

// Everything about the options that can be known without reading an input: impossible values are
// usage errors, missing input files bad input, all before any work starts.
void check_options(const GenerateOptions& o) {
  if (o.out.empty()) throw UsageError("--out: the output directory name is empty");
  if (!o.guide.empty() && !o.guide_cmd.empty()) {
    throw UsageError("generate: give either --guide or --guide-cmd, not both");
  }
  if (o.image.empty() == o.image_cmd.empty()) {
    throw UsageError("generate: give either --image or --image-cmd");
  }
  if (!o.image_cmd.empty() && o.prompt.empty()) {
    throw UsageError("--image-cmd: needs --prompt (the text the picture is made from)");
  }
  if (!o.prompt.empty() && !o.caption_cmd.empty()) {
    throw UsageError("generate: give either --prompt or --caption-cmd, not both");
  }
  if (!o.enhance_cmd.empty() && o.texture_size == 0) {
    throw UsageError("--enhance-cmd: enhances the texture, but --texture-size 0 makes none");
  }
  if (!o.caption_cmd.empty() && o.texture_size == 0) {
    throw UsageError("--caption-cmd: the caption is the painter's prompt, but --texture-size 0 makes no texture");
  }
  if (o.enhance_views < 1 || o.enhance_views > 36) {
    throw UsageError(fmt::format("--enhance-views: must be 1..36, got {}", o.enhance_views));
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
  positive(o.image_timeout_s, "--image-timeout");
  positive(o.caption_timeout_s, "--caption-timeout");
  positive(o.enhance_timeout_s, "--enhance-timeout");
  if (o.guide_thickness != 0.0) positive(o.guide_thickness, "--guide-thickness");
  if (o.drape_frames < 1 || o.drape_frames > 2400) {
    throw UsageError(fmt::format("--drape-frames: must be 1..2400, got {}", o.drape_frames));
  }
  if (o.drape_substeps < 1 || o.drape_substeps > 1000) {
    throw UsageError(fmt::format("--drape-substeps: must be 1..1000, got {}", o.drape_substeps));
  }
  if (o.repack_padding < 0 || o.repack_padding > 256) {
    throw UsageError(fmt::format("--repack-padding: must be 0..256 texels, got {}", o.repack_padding));
  }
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
  command(o.enhance_cmd, "--enhance-cmd", {{"render", ""}, {"mask", ""}, {"depth", ""}, {"out", ""}, {"prompt", ""}});
  command(o.image_cmd, "--image-cmd", {{"prompt", ""}, {"out", ""}});
  command(o.caption_cmd, "--caption-cmd", {{"image", ""}, {"out", ""}});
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
  const GenerateResult g = stage.run([&] {
    const fs::path scratch = stage.path() / ".scratch";
    fs::create_directories(scratch);
    GenerateResult result = run_generate(o, scratch);
    std::error_code ec;
    fs::remove_all(scratch, ec);
    return result;
  });
  if (o.on_progress) o.on_progress({.stage = "export", .fraction = 0.95});
  nlohmann::json report = generate_report(o, g);
  stage.run([&] { write_generate_outputs(stage.path(), o, g, report); });
  stage.publish();
  if (o.on_progress) o.on_progress({.stage = "done", .fraction = 1.0});
  for (const auto& w : g.warnings) warn("{}", w);
  return report;
}

}  // namespace gg
