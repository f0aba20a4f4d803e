#include <string>
#include <vector>

#include <fmt/core.h>

#include "commands.h"
#include "gg/core/log.h"
#include "gg/core/staging_dir.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/render/pictures.h"

namespace gg::cli {

void register_render(CLI::App& app) {
  struct Args {
    std::string mesh, out;
    int views = 8;
    int size = 512;
    bool wireframe = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "render", "Render turntable views of a mesh and a contact sheet (PNG)");
  cmd->add_option("mesh", a->mesh, "Mesh file (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_option("--out", a->out, "Output directory (view_XX.png, contact_sheet.png)")->required();
  cmd->add_option("--views", a->views, "Number of turntable views")->check(CLI::Range(1, 360));
  cmd->add_option("--size", a->size, "Image width and height in pixels")->check(CLI::Range(16, 4096));
  cmd->add_flag("--wireframe", a->wireframe,
                "Overlay the triangle edges, coloured by smallest angle (green good, red bad)");
  cmd->callback([a] {
    const TriMesh mesh = read_mesh(a->mesh);
    PictureOptions o;
    o.size = a->size;
    o.wireframe = a->wireframe;
    const std::vector<cv::Mat> pics = render_turntable(mesh.V, mesh.F, a->views, o);
    StagingDir stage(a->out);
    std::vector<std::string> labels;
    stage.run([&] {
      for (int i = 0; i < a->views; ++i) {
        write_png(pics[i], stage.path() / fmt::format("view_{:02d}.png", i));
        labels.push_back(fmt::format("view {:02d}, azimuth {:.0f}", i, 360.0 * i / a->views));
      }
      write_png(make_contact_sheet(pics, labels), stage.path() / "contact_sheet.png");
    });
    stage.publish();
    info("render: {} views of {} written to {}", a->views, a->mesh, a->out);
  });
}

}  // namespace gg::cli
