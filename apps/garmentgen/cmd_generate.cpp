#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "deform_options.h"
#include "format_option.h"
#include "validators.h"
#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/image_io.h"
#include "gg/pipeline/example_image.h"
#include "gg/pipeline/garment_files.h"
#include "gg/pipeline/generate.h"
#include "gg/render/pictures.h"

namespace gg::cli {
namespace {

// Machine-readable progress for programs that run generate (the studio): one JSON object per line
// appended to a file, and a small front render of the deforming garment rewritten every few seconds.
class ProgressWriter {
 public:
  ProgressWriter(const std::string& json_path, std::string preview_path)
      : preview_path_(std::move(preview_path)) {
    if (!json_path.empty()) {
      file_ = std::fopen(json_path.c_str(), "a");
      if (!file_) throw IoError(json_path + ": cannot open for writing");
    }
  }
  ~ProgressWriter() {
    if (file_) std::fclose(file_);
  }
  ProgressWriter(const ProgressWriter&) = delete;
  ProgressWriter& operator=(const ProgressWriter&) = delete;

  void operator()(const GenerateProgress& p) {
    using Clock = std::chrono::steady_clock;
    const auto now = Clock::now();
    const bool iteration = p.iteration >= 0;
    if (!preview_path_.empty() && iteration && p.V && p.F &&
        (!previewed_ || now - last_preview_ > std::chrono::seconds(2))) {
      last_preview_ = now;
      previewed_ = true;
      PictureOptions po;
      po.size = 256;
      const std::vector<cv::Mat> views = render_turntable(*p.V, *p.F, 1, po);
      write_atomically(preview_path_, [&](const std::filesystem::path& tmp) {
        write_png(views.front(), tmp);
      });
      ++previews_;
    }
    if (!file_) return;
    // Iterations at most 5 per second (and the last one); stage changes always.
    const bool last = iteration && p.iteration == p.iterations;
    if (iteration && !last && now - last_line_ < std::chrono::milliseconds(200)) return;
    last_line_ = now;
    nlohmann::json j;
    j["stage"] = p.stage;
    j["progress"] = p.fraction;
    if (iteration) {
      j["iteration"] = p.iteration;
      j["iterations"] = p.iterations;
    }
    if (p.log) {
      j["total"] = p.log->total;
      j["terms"] = p.log->terms;
    }
    if (previews_ > 0) j["previews"] = previews_;
    const std::string line = j.dump() + "\n";
    std::fwrite(line.data(), 1, line.size(), file_);
    std::fflush(file_);
  }

 private:
  std::FILE* file_ = nullptr;
  std::string preview_path_;
  std::chrono::steady_clock::time_point last_line_{}, last_preview_{};
  bool previewed_ = false;
  int previews_ = 0;
};

}  // namespace

void register_generate(CLI::App& app) {
  struct Args {
    GenerateOptions o;
    std::string image, mask, guide, out, progress_json, preview, formats = "obj,glb";
    DeformCliOptions deform;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "generate", "Image (+ template) -> simulation-ready 3D garment in the image's frame");
  auto* img = cmd->add_option("--image", a->image, "Garment picture (PNG/JPEG; alpha used as mask)");
  cmd->add_option("--image-cmd", a->o.image_cmd,
                  "Text -> picture program instead of --image, e.g. \"gen.py {prompt} {out}\" (needs "
                  "--prompt; docs/PLUGINS.md)")
      ->excludes(img);
  cmd->add_option("--image-timeout", a->o.image_timeout_s, "Seconds before --image-cmd is killed")
      ->capture_default_str()
      ->check(positive_finite());
  auto* m = cmd->add_option("--mask", a->mask, "Garment mask image (> 127 inside)");
  cmd->add_option("--mask-cmd", a->o.mask_cmd,
                  "External segmenter writing a mask PNG, e.g. \"rembg i {image} {out}\" (run "
                  "without a shell)")
      ->excludes(m);
  cmd->add_option("--mask-timeout", a->o.mask_timeout_s, "Seconds before --mask-cmd is killed")
      ->capture_default_str()
      ->check(positive_finite());
  cmd->add_flag("--sketch", a->o.sketch, "The image is a line drawing");
  cmd->add_option("--template", a->o.template_spec,
                  "Built-in template (tshirt, tank-top, dress, skirt, trousers), a mesh file, or auto")
      ->capture_default_str();
  auto* g = cmd->add_option("--guide", a->guide, "Guide mesh made by any image-to-3D tool");
  cmd->add_option("--guide-cmd", a->o.guide_cmd,
                  "External guide program, e.g. \"tool --in {image} --mask {mask} --out {out}\" "
                  "(run without a shell)")
      ->excludes(g);
  cmd->add_option("--guide-timeout", a->o.guide_timeout_s, "Seconds before --guide-cmd is killed")
      ->capture_default_str()
      ->check(positive_finite());
  cmd->add_option("--guide-thickness", a->o.guide_thickness,
                  "Inflated guide depth/width (default: the template's)")
      ->check(positive_finite());
  cmd->add_option("--texture-size", a->o.texture_size,
                  "Texture atlas size in pixels, 16..8192 (0: no texture; default 1024 when the "
                  "template has UVs)")
      ->check(texture_size(true));
  auto* repack = cmd->add_flag("--repack-uvs", a->o.repack_uvs,
                                "Repack the template's UV islands to fill the atlas at one texel density "
                                "(changes the UVs; default: the template's UVs are kept)");
  cmd->add_option("--repack-padding", a->o.repack_padding, "Texels between repacked UV islands")
      ->capture_default_str()
      ->check(CLI::Range(0, 256))
      ->needs(repack);
  cmd->add_option("--back-image", a->o.back_image, "Photo of the garment's back, framed like the front");
  cmd->add_option("--painter-cmd", a->o.painter_cmd,
                  "External painter for unseen views: PROG ARGS {render} {mask} {depth} {out} {prompt}");
  cmd->add_option("--painter-timeout", a->o.painter_timeout_s, "Seconds before one --painter-cmd run is killed")
      ->capture_default_str()
      ->check(positive_finite());
  auto* prompt = cmd->add_option("--prompt", a->o.prompt,
                                 "Text prompt for --image-cmd and the painter (default: the caption from "
                                 "--caption-cmd, else \"a garment\")");
  cmd->add_option("--caption-cmd", a->o.caption_cmd,
                  "Captioning program writing a text file, e.g. \"blip.py {image} {out}\"; the caption is "
                  "the painter's prompt")
      ->excludes(prompt);
  cmd->add_option("--caption-timeout", a->o.caption_timeout_s, "Seconds before --caption-cmd is killed")
      ->capture_default_str()
      ->check(positive_finite());
  cmd->add_option("--enhance-cmd", a->o.enhance_cmd,
                  "Texture enhancement program run per textured view: PROG ARGS {render} {mask} {depth} "
                  "{prompt} {out}; its images are back-projected into the atlas");
  cmd->add_option("--enhance-views", a->o.enhance_views, "Orbit views handed to --enhance-cmd")
      ->capture_default_str()
      ->check(CLI::Range(1, 36));
  cmd->add_option("--enhance-timeout", a->o.enhance_timeout_s, "Seconds before one --enhance-cmd run is killed")
      ->capture_default_str()
      ->check(positive_finite());
  CLI::Option* body = cmd->add_option("--body", a->o.body,
                  "After texturing, fit this body (default, FILE.npz or a body mesh) and drape the garment on it");
  cmd->add_option("--drape-frames", a->o.drape_frames, "With --body: frames of the drape, 24 per second")
      ->capture_default_str()
      ->check(CLI::Range(1, 2400))
      ->needs(body);
  cmd->add_option("--drape-substeps", a->o.drape_substeps, "With --body: cloth solver substeps per drape frame")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000))
      ->needs(body);
  cmd->add_option("--template-units", a->o.template_units,
                  "Unit of the template file: m, dm, cm or mm (default: inferred from its size)");
  cmd->add_option("--garment-height", a->o.garment_height_m, "Height of the result in metres (overrides the template's size)")
      ->check(positive_finite());
  cmd->add_option("--garment-width", a->o.garment_width_m, "Width of the result in metres (overrides the template's size)")
      ->check(positive_finite());
  cmd->add_option("--format", a->formats, "Mesh files to write: any of obj, glb, ply, usda, comma-separated")
      ->capture_default_str()
      ->check(mesh_formats_validator());
  cmd->add_option("--out", a->out, "Output directory")->required()->check(non_empty());
  cmd->add_option("--progress-json", a->progress_json,
                  "Append machine-readable progress to this file (one JSON object per line)");
  cmd->add_option("--preview", a->preview,
                  "Rewrite this PNG with a front render of the deforming garment every 2 s");
  a->deform.add_to(cmd);
  // The options write into *a: keep it alive for as long as the subcommand exists, also when a
  // caller replaces the final callback (batch checks manifest options by parsing them here).
  cmd->preparse_callback([a](std::size_t) {});
  cmd->callback([a] {
    GenerateOptions o = a->o;
    o.image = a->image;
    o.mask = a->mask;
    o.guide = a->guide;
    o.out = a->out;
    o.formats = parse_mesh_formats(a->formats);
    o.deform = a->deform.resolve(GenerateOptions::default_generate_config());
    o.extra_terms = a->deform.extra_terms();  // a bad model fails before any output
    std::shared_ptr<ProgressWriter> progress;
    if (!a->progress_json.empty() || !a->preview.empty()) {
      progress = std::make_shared<ProgressWriter>(a->progress_json, a->preview);
      o.on_progress = [progress](const GenerateProgress& p) { (*progress)(p); };
    }
    generate_garment(o);
    info("generate: results in {} (open report.html)", a->out);
  });

  struct ExampleArgs {
    std::string kind = "tshirt", out;
    int height = 800;
  };
  auto e = std::make_shared<ExampleArgs>();
  auto* ex = app.add_subcommand("example-image", "Write a garment picture drawn by code (for trying generate)");
  ex->add_option("kind", e->kind, "tshirt, longsleeve or dress")->capture_default_str();
  ex->add_option("--out", e->out, "Output PNG")->required();
  ex->add_option("--height", e->height, "Image height in pixels")->check(CLI::Range(64, 8192));
  ex->callback([e] { write_png(make_example_photo(e->kind, e->height), e->out); });
}

}  // namespace gg::cli
