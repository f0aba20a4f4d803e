#include <string>

#include "commands.h"
#include "gg/core/log.h"
#include "gg/sim/simulate.h"

namespace gg::cli {

void register_simulate(CLI::App& app) {
  struct Args {
    std::string garment, body, out, units, body_units, pin;
    sim::DrapeOptions drape;
    bool no_self_collision = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "simulate", "Drape a garment on a body with the cloth simulator (XPBD); writes draped.obj, "
                  "simulation.glb, stats.json and turntable.png");
  cmd->add_option("--garment", a->garment, "Garment mesh (.obj/.ply/.gltf/.glb), any unit")->required();
  cmd->add_option("--body", a->body, "Body mesh, in the garment's frame (and unit, unless --body-units)")->required();
  cmd->add_option("--out", a->out, "Output directory")->required();
  cmd->add_option("--frames", a->drape.frames, "Frames to simulate (the maximum with --until-static)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--fps", a->drape.fps, "Frames per second")->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--substeps", a->drape.cloth.substeps, "Solver substeps per frame")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--limit-iterations", a->drape.cloth.limit_iterations,
                  "Rounds of (strain limit, body projection) per substep after the collision pass")
      ->check(CLI::Range(0, 1000));
  cmd->add_flag("--until-static", a->drape.until_static,
                "Stop once fewer than 1.5% of the vertices move more than 0.3 mm in a frame");
  cmd->add_option("--units", a->units,
                  "Unit of garment and body files: m, dm, cm or mm (default: inferred from the "
                  "garment's size)");
  cmd->add_option("--body-units", a->body_units,
                  "Unit of the body file when it differs from the garment's: m, dm, cm or mm");
  cmd->add_option("--pin", a->pin,
                  "Pinned vertices: a file of 0-based vertex indices of the garment file, or a "
                  "group: waistband (= top-rim), top-edge, none");
  cmd->add_flag("--no-self-collision", a->no_self_collision, "Switch self-collision off");
  cmd->add_option("--dressing-frames", a->drape.dressing.frames,
                  "Frames over which a body that crosses the garment grows from eroded to full size, "
                  "gravity off (0: no dressing phase; counted in --frames)")
      ->check(CLI::Range(0, 100000));
  cmd->add_flag("--flat-rest", a->drape.cloth.flat_rest,
                "Bending rest angles flat instead of measured on the garment");
  cmd->callback([a] {
    sim::SimulateOptions o;
    o.garment = a->garment;
    o.body = a->body;
    o.out = a->out;
    o.units = a->units;
    o.body_units = a->body_units;
    o.pin = a->pin;
    o.drape = a->drape;
    o.drape.cloth.self_collision = !a->no_self_collision;
    const sim::SimulateSummary s = sim::run_simulate(o);
    info("simulate: {} frames{}; mean strain {:.2f}%, max {:.1f}%, {:.2f}% of vertices inside the body",
         s.frames_run, s.reached_static ? " (static)" : "", 100 * s.final.mean_strain,
         100 * s.final.max_strain, 100 * s.penetrating_fraction);
  });
}

}  // namespace gg::cli
