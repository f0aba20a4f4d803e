#include <string>

#include "commands.h"
#include "gg/body/fit_job.h"
#include "gg/core/log.h"

namespace gg::cli {

void register_fit(CLI::App& app) {
  auto o = std::make_shared<body::FitJobOptions>();
  auto garment = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "fit", "Fit a body to a garment: rigid + scale, then pose and shape, then push it out of the garment");
  cmd->add_option("--garment", *garment, "Garment mesh (.obj/.ply/.gltf/.glb), any unit")->required();
  cmd->add_option("--body", o->body, "default (garmentgen's body), FILE.npz (SMPL-family model) or a body mesh")
      ->capture_default_str();
  cmd->add_option("--out", *out, "Output directory: body.obj, report.json, fit.png")->required();
  cmd->add_option("--units", o->units, "Garment unit m|dm|cm|mm (default: inferred from its size)");
  cmd->add_option("--body-units", o->body_units, "Unit of a body mesh file (default: inferred from its size)");
  cmd->add_option("--margin", o->fit.margin, "Gap between garment and body aimed at, metres")
      ->check(CLI::Range(0.0, 0.05))->capture_default_str();
  cmd->add_option("--sleeve-weight", o->fit.sleeve_weight,
                  "Weight of the arms-into-sleeves term (0: off; docs/BODY.md)")
      ->check(CLI::Range(0.0, 1e6))->capture_default_str();
  cmd->add_option("--shape-prior", o->fit.shape_prior, "Weight of the shape prior (docs/BODY.md)")
      ->check(CLI::Range(0.0, 1e6))->capture_default_str();
  cmd->add_flag("!--no-pose", o->fit.fit_pose, "Keep the body's pose (rigid + shape only)");
  cmd->add_flag("!--no-shape", o->fit.fit_shape, "Keep the body's shape (rigid + pose only)");
  cmd->callback([o, garment, out] {
    o->garment = *garment;
    o->out = *out;
    const auto j = body::run_fit_job(*o);
    const auto& fin = j["stages"].back()["after"];
    info("fit: units {} ({}), mean distance {:.1f} mm, {} garment vertices inside the body; results in {}",
         j["units"]["unit"].get<std::string>(), j["units"]["inferred"].get<bool>() ? "inferred" : "given",
         1000 * fin["mean_distance_m"].get<double>(), fin["penetrating_vertices"].get<int>(), *out);
  });
}

}  // namespace gg::cli
