// garmentgen texture: the texture stage alone on a mesh whose front faces the image.
// garmentgen paint: the classical painter as a program (the reference for --painter-cmd).
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "validators.h"
#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/staging_dir.h"
#include "gg/guide/fit_mesh_to_mask.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/io/obj.h"
#include "gg/pipeline/report_json.h"
#include "gg/render/pictures.h"
#include "gg/texture/estimate_texture.h"
#include "gg/texture/pack_uv_islands.h"
#include "gg/pipeline/export_garment.h"
#include "gg/texture/painter.h"
#include "gg/texture/textured_render.h"

namespace gg::cli {

namespace {

cv::Mat read_mask(const std::string& path, cv::Size size) {
  cv::Mat m = read_image(path);
  cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  if (m.size() != size)
    throw InvalidInputError(fmt::format("{}: mask is {}x{}, the image {}x{}", path, m.cols, m.rows,
                                        size.width, size.height));
  return m > 127;
}

void make_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create directory: {}", dir.string(), ec.message()));
}

struct TextureArgs {
  std::string mesh, image, mask, back, painter_cmd, out, prompt = "a garment";
  int size = 1024, padding = 16, max_views = 6, views = 8, repack_padding = 8;
  bool repack_uvs = false;
  double painter_timeout_s = 600.0;
  bool no_view_selection = false, no_mirror = false;
};

// The texture stage, every output written into the staging folder, then published.
void texture_into(const TextureArgs& a, StagingDir& stage) {
  TriMesh mesh = read_mesh(a.mesh);
  check_has_shape(mesh, a.mesh);
  if (!mesh.has_uvs()) throw InvalidInputError(fmt::format("{}: the mesh has no UVs", a.mesh));
  std::optional<PackedUvs> packing;
  if (a.repack_uvs) {
    packing = pack_uv_islands(mesh.V, mesh.F, mesh.UV, mesh.FUV, {.atlas_size = a.size, .padding = a.repack_padding});
    mesh.UV = packing->UV;
  }
  const cv::Mat rgba = read_image_rgba(a.image);
  cv::Mat image;
  cv::cvtColor(rgba, image, cv::COLOR_BGRA2BGR);
  cv::Mat mask;
  if (!a.mask.empty()) {
    mask = read_mask(a.mask, image.size());
  } else {
    std::vector<cv::Mat> ch;
    cv::split(rgba, ch);
    if (cv::countNonZero(ch[3] < 255) > 0) {
      mask = ch[3] > 127;
    } else {
      cv::Mat gray_min;
      cv::min(ch[0], ch[1], gray_min);
      cv::min(gray_min, ch[2], gray_min);
      mask = gray_min < 250;
    }
  }
  if (cv::countNonZero(mask) == 0) throw InvalidInputError(fmt::format("{}: the garment mask is empty", a.image));
  // No pixel_from_xy: the mesh's XY bounding box fitted into the mask's (gg/guide/fit_mesh_to_mask.h).
  const PixelFromXy A = fit_mesh_to_mask(mesh.V, mask);

  const std::filesystem::path dir = stage.path();
  make_dir(dir / "renders");
  TextureInputs in;
  in.prompt = a.prompt;
  if (!a.back.empty()) {
    in.back_image = read_image(a.back);
    if (in.back_image.size() != image.size())
      cv::resize(in.back_image, in.back_image, image.size(), 0, 0, cv::INTER_AREA);
  }
  std::unique_ptr<Painter> painter;
  if (!a.painter_cmd.empty()) {
    painter = std::make_unique<CommandPainter>(a.painter_cmd, dir / "painter", a.painter_timeout_s);
    in.painter = painter.get();
  }
  TextureOptions o;
  o.size = a.size;
  o.padding = a.padding;
  o.max_views = a.max_views;
  o.view_selection = !a.no_view_selection;
  o.mirrored_back = !a.no_mirror;
  const TextureResult r = estimate_texture(mesh, image, mask, A, in, o);

  write_png(r.texture, dir / "texture.png");
  ObjWriteOptions oo;
  oo.texture_path = dir / "texture.png";
  write_obj(mesh, dir / "garment.obj", oo);
  MeshWriteOptions mo;
  mo.texture = r.texture;
  write_mesh(mesh, dir / "garment.glb", mo);
  nlohmann::json report = report_header("texture", "mesh");
  for (const auto& [k, v] : r.report.items()) report[k] = v;
  put_path(report, "mesh_file", a.mesh);
  const nlohmann::json density = texel_density(mesh, a.size);
  for (const auto& [k, v] : density.items()) report[k] = v;
  if (packing) {
    report["uv_layout"] = {{"source", "repacked"},
                           {"islands", packing->islands.size()},
                           {"padding_texels", a.repack_padding},
                           {"template_uv_coverage", packing->coverage_before},
                           {"uv_coverage", packing->coverage_after}};
  } else {
    report["uv_layout"] = {{"source", "mesh"}};
  }
  put_path(report, "image_file", a.image);
  if (!a.mask.empty()) put_path(report, "mask_file", a.mask);
  report["image_camera"]["pixel_from_xy"] = {{A(0, 0), A(0, 1), A(0, 2)}, {A(1, 0), A(1, 1), A(1, 2)}};
  write_text_file(dir / "report.json", report.dump(2) + "\n");
  const std::vector<cv::Mat> pics = render_textured_turntable(mesh, r.texture, a.views);
  std::vector<std::string> labels;
  for (int i = 0; i < a.views; ++i) {
    write_png(pics[i], dir / "renders" / fmt::format("view_{:02d}.png", i));
    labels.push_back(fmt::format("azimuth {:.0f}", 360.0 * i / a.views));
  }
  write_png(make_contact_sheet(pics, labels), dir / "renders" / "contact_sheet.png");
  stage.publish();
  info("texture: {}x{} atlas, {:.1f}% painted by views, {:.1f}% filled, written to {}", a.size,
       a.size, 100.0 * r.report["painted_fraction"].get<double>(),
       100.0 * r.report["harmonic_fill_fraction"].get<double>(), a.out);
}

}  // namespace

void register_texture(CLI::App& app) {
  auto a = std::make_shared<TextureArgs>();
  auto* cmd = app.add_subcommand(
      "texture",
      "Texture a mesh (with UVs, front facing +Z) from an image: back-projection, view selection, "
      "fill, padding");
  cmd->add_option("--mesh", a->mesh, "Mesh with UVs (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_option("--image", a->image, "Front image of the garment")->required();
  cmd->add_option("--mask", a->mask,
                  "Garment mask (white = garment); default: the image's alpha if it has one, "
                  "else every non-white pixel (any channel < 250)");
  cmd->add_option("--back-image", a->back,
                  "Photo of the back, framed like the front (default: the mirrored front)");
  cmd->add_option("--painter-cmd", a->painter_cmd,
                  "External painter: \"PROG ARGS {render} {mask} {depth} {out} {prompt}\" (run "
                  "without a shell); default: the classical painter");
  cmd->add_option("--painter-timeout", a->painter_timeout_s, "Seconds before one --painter-cmd run is killed")
      ->capture_default_str()
      ->check(positive_finite());
  cmd->add_option("--prompt", a->prompt, "Prompt passed to the painter");
  cmd->add_option("--texture-size", a->size, "Atlas width and height, 16..8192")->check(texture_size(false));
  cmd->add_option("--padding", a->padding, "Gutter padding in texels")->check(CLI::Range(0, 256));
  auto* repack = cmd->add_flag("--repack-uvs", a->repack_uvs,
                               "Repack the mesh's UV islands to fill the atlas at one texel density (the "
                               "written meshes get the new UVs)");
  cmd->add_option("--repack-padding", a->repack_padding, "Texels between repacked UV islands")
      ->check(CLI::Range(0, 256))
      ->needs(repack);
  cmd->add_option("--max-views", a->max_views, "Painted views at most")->check(CLI::Range(0, 24));
  cmd->add_flag("--no-view-selection", a->no_view_selection, "Only the front (and back) images");
  cmd->add_flag("--no-mirrored-back", a->no_mirror, "Without --back-image, leave the back to the fill");
  cmd->add_option("--views", a->views, "Turntable renders")->check(CLI::Range(1, 72));
  cmd->add_option("--out", a->out,
                  "Output directory: texture.png, garment.obj/.mtl, garment.glb, report.json, renders/")
      ->required()
      ->check(non_empty());
  cmd->callback([a] {
    if (!a->painter_cmd.empty()) {
      try {  // an unknown placeholder is a usage error, found before any work
        CommandPainter(a->painter_cmd, {}, a->painter_timeout_s);
      } catch (const InvalidInputError& e) {
        throw UsageError(std::string("--painter-cmd: ") + e.what());
      }
    }
    for (const std::string& f : {a->mesh, a->image, a->mask, a->back}) {
      std::error_code ec;
      if (!f.empty() && !std::filesystem::exists(f, ec)) throw IoError(f + ": no such file");
    }
    StagingDir stage(a->out);  // before any work: a foreign --out or a concurrent run is refused
    stage.run([&] { texture_into(*a, stage); });
  });
}

void register_paint(CLI::App& app) {
  struct Args {
    std::string render, mask, depth, out, prompt;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "paint", "Classical painter: fill the masked pixels of a view from the others (for --painter-cmd)");
  cmd->add_option("--render", a->render, "View image (PNG)")->required();
  cmd->add_option("--mask", a->mask, "Pixels to paint (white)")->required();
  cmd->add_option("--depth", a->depth, "Depth map (0 = off the mesh: not used as a source)");
  cmd->add_option("--prompt", a->prompt, "Ignored by the classical painter");
  cmd->add_option("--out", a->out, "Output image (PNG)")->required();
  cmd->callback([a] {
    const cv::Mat render = read_image(a->render);
    const cv::Mat to_fill = read_mask(a->mask, render.size());
    cv::Mat known;
    if (!a->depth.empty()) {
      cv::Mat d = read_image(a->depth);
      cv::cvtColor(d, d, cv::COLOR_BGR2GRAY);
      if (d.size() != render.size())
        throw InvalidInputError(fmt::format("{}: depth size differs from the render", a->depth));
      known = d > 0;
    }
    write_png(inpaint_classical(render, to_fill, known), a->out);
  });
}

}  // namespace gg::cli
