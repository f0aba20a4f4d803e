#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "deform_options.h"
#include "format_option.h"
#include "validators.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/staging_dir.h"
#include "gg/deform/deform.h"
#include "gg/pipeline/deform_outputs.h"
#include "gg/io/mesh_io.h"
#include "gg/pipeline/report_json.h"
#include "gg/pipeline/template_library.h"

namespace gg::cli {

void register_deform(CLI::App& app) {
  struct Args {
    std::string templ, guide, out, formats = "obj";
    DeformCliOptions deform;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "deform", "Deform a template toward a coarse watertight guide mesh (Jacobians + Poisson)");
  cmd->add_option("--template", a->templ,
                  "Template mesh (.obj/.ply/.gltf/.glb) or a built-in name (tshirt, tank-top, dress, skirt, trousers)")
      ->required();
  cmd->add_option("--guide", a->guide, "Guide mesh, watertight and coarse")->required();
  cmd->add_option("--out", a->out, "Output directory")->required()->check(non_empty());
  cmd->add_option("--format", a->formats, "Mesh files to write: any of obj, glb, ply, usda, comma-separated")
      ->capture_default_str()
      ->check(mesh_formats_validator());
  a->deform.add_to(cmd);
  cmd->callback([a] {
    const DeformConfig config = a->deform.resolve(DeformConfig{});
    const TermFactory extra_terms = a->deform.extra_terms();  // a bad model fails before any output
    StagingDir stage(a->out);  // before any work: a foreign --out or a concurrent run is refused
    const TriMesh templ = load_template(a->templ);
    const TriMesh guide = read_mesh(a->guide);
    check_has_shape(templ, a->templ);
    check_has_shape(guide, a->guide);
    const DeformResult r = with_source(a->templ, [&] {
      DeformResult d = deform_to_guide(templ, guide, config, {}, {}, extra_terms);
      require_numerical_success(d);
      return d;
    });
    nlohmann::json extra = report_header("deform", "guide");
    if (is_builtin_template(a->templ)) {
      extra["template"] = a->templ;
    } else {
      put_path(extra, "template_file", a->templ);
    }
    put_path(extra, "guide_file", a->guide);
    stage.run([&] {
      write_deform_outputs(stage.path(), templ, guide, r, config, extra, parse_mesh_formats(a->formats));
      stage.publish();
    });
    info("deform: {}; results in {}", r.stop_reason, a->out);
  });
}

}  // namespace gg::cli
