#include <string>
#include <vector>

#include "commands.h"
#include "deform_options.h"
#include "validators.h"
#include "gg/core/log.h"
#include "gg/io/image_io.h"
#include "gg/pipeline/example_image.h"
#include "gg/pipeline/generate.h"

namespace gg::cli {

void register_generate(CLI::App& app) {
  struct Args {
    GenerateOptions o;
    std::string image, mask, guide, out;
    DeformCliOptions deform;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "generate", "Image (+ template) -> simulation-ready 3D garment in the image's frame");
  cmd->add_option("--image", a->image, "Garment picture (PNG/JPEG; alpha used as mask)")->required();
  cmd->add_option("--mask", a->mask, "Garment mask image (> 127 inside)");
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
  cmd->add_option("--back-image", a->o.back_image, "Photo of the garment's back, framed like the front");
  cmd->add_option("--painter-cmd", a->o.painter_cmd,
                  "External painter for unseen views: PROG ARGS {render} {mask} {depth} {out} {prompt}");
  cmd->add_option("--painter-timeout", a->o.painter_timeout_s, "Seconds before one --painter-cmd run is killed")
      ->capture_default_str()
      ->check(positive_finite());
  cmd->add_option("--prompt", a->o.prompt, "Text prompt passed to the painter")->capture_default_str();
  cmd->add_option("--out", a->out, "Output directory")->required()->check(non_empty());
  a->deform.add_to(cmd);
  cmd->callback([a] {
    GenerateOptions o = a->o;
    o.image = a->image;
    o.mask = a->mask;
    o.guide = a->guide;
    o.out = a->out;
    o.deform = a->deform.resolve(GenerateOptions::default_generate_config());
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
