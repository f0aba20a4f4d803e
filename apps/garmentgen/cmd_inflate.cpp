#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.h"
#include "validators.h"
#include "gg/core/log.h"
#include "gg/guide/inflate.h"
#include "gg/guide/load_image.h"
#include "gg/guide/segment.h"
#include "gg/io/mesh_io.h"

namespace gg::cli {

void register_inflate(CLI::App& app) {
  struct Args {
    std::string image, mask, out;
    bool sketch = false;
    double depth_to_width = InflateOptions{}.depth_to_width;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "inflate", "Build the guide mesh of a garment picture by silhouette inflation");
  cmd->add_option("--image", a->image, "Garment picture (PNG/JPEG; alpha used when present)")
      ->required();
  cmd->add_option("--mask", a->mask, "Garment mask image (> 127 inside) instead of segmenting");
  cmd->add_flag("--sketch", a->sketch, "The picture is a line drawing (strokes filled from outside)");
  cmd->add_option("--out", a->out, "Guide mesh to write (.obj/.ply/.glb)")->required();
  cmd->add_option("--depth-to-width", a->depth_to_width,
                  "Guide depth / width (the template's ratio)")
      ->check(positive_finite());
  cmd->callback([a] {
    const GarmentImage image = load_garment_image(a->image);
    cv::Mat mask;
    if (!a->mask.empty()) {
      mask = read_mask(a->mask, image.bgr.size());
      info("inflate: mask from {}", a->mask);
    } else {
      SegmentOptions so;
      so.sketch = a->sketch;
      SegmentResult seg = segment_garment(image, so);
      for (const std::string& w : seg.warnings) warn("inflate: {}", w);
      info("inflate: mask by {}", seg.method);
      mask = seg.mask;
    }
    InflateOptions options;
    options.depth_to_width = a->depth_to_width;
    const InflateResult r = inflate_mask(mask, options);
    write_mesh(r.mesh, a->out);
    const PixelFromXy& A = r.pixel_from_xy;
    info("inflate: {} vertices, {} faces written to {}", r.mesh.num_vertices(), r.mesh.num_faces(),
         a->out);
    fmt::print("pixel_from_xy: [[{}, {}, {}], [{}, {}, {}]]\n", A(0, 0), A(0, 1), A(0, 2), A(1, 0),
               A(1, 1), A(1, 2));
  });
}

}  // namespace gg::cli
