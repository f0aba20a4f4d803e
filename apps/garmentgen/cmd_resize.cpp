#include <string>

#include <fmt/core.h>

#include "commands.h"
#include "validators.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/units.h"
#include "gg/sim/resize.h"

namespace gg::cli {

void register_resize(CLI::App& app) {
  struct Args {
    std::string garment, out, measure, units;
    double scale = 0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "resize", "Resize a garment (isotropic --scale or per-measure --measure), keeping UVs and "
                "topology; the result is its own rest shape");
  cmd->add_option("--garment", a->garment, "Garment mesh (.obj/.ply/.gltf/.glb)")->required();
  auto* scale = cmd->add_option("--scale", a->scale, "Isotropic scale factor")
                    ->check(positive_finite());
  auto* measure = cmd->add_option(
      "--measure", a->measure,
      "Target measures in metres, e.g. chest=0.96,length=0.70 (chest, hem, length, width)");
  scale->excludes(measure);
  cmd->add_option("--units", a->units,
                  "Unit of the garment file: m, dm, cm or mm (default: inferred from its size)");
  cmd->add_option("--out", a->out, "Output mesh (.obj keeps the UVs; .ply, .glb)")->required();
  cmd->callback([a, scale, measure] {
    if (scale->count() + measure->count() != 1) {
      throw CLI::ValidationError("resize", "give --scale S or --measure NAME=M,...");
    }
    TriMesh mesh = read_mesh(a->garment);
    const double longest = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).maxCoeff();
    const UnitChoice unit = choose_unit(a->units, longest, "--units");
    const double mpu = metres_per_unit(unit.unit);
    Eigen::Vector3d s = Eigen::Vector3d::Constant(a->scale);
    const sim::GarmentMeasures before = sim::measure_garment(mesh.V * mpu, mesh.F);
    if (measure->count()) {
      s = sim::scale_for_measures(before, sim::parse_measures(a->measure, "--measure"));
    }
    mesh.V = sim::scale_about_centre(mesh.V, s);
    mesh.N.resize(0, 3);  // normals of an anisotropically scaled mesh are recomputed by readers
    mesh.FN.resize(0, 3);
    write_mesh(mesh, a->out);
    const sim::GarmentMeasures after = sim::measure_garment(mesh.V * mpu, mesh.F);
    info("resize: {} read as {}{}; scale x {:.4f} y {:.4f} z {:.4f}", a->garment,
         unit_name(unit.unit), unit.inferred ? " (inferred)" : "", s.x(), s.y(), s.z());
    info("resize: chest {:.3f} -> {:.3f} m, hem {:.3f} -> {:.3f} m, length {:.3f} -> {:.3f} m, "
         "width {:.3f} -> {:.3f} m; wrote {}",
         before.chest, after.chest, before.hem, after.hem, before.length, after.length,
         before.width, after.width, a->out);
  });
}

}  // namespace gg::cli
