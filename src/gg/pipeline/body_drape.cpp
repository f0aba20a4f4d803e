#include "gg/pipeline/body_drape.h"

#include <algorithm>
#include <cmath>

#include "gg/body/fit_job.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/units.h"
#include "gg/mesh/weld.h"
#include "gg/sim/drape.h"

namespace gg {
namespace fs = std::filesystem;

nlohmann::json fit_and_drape(const TriMesh& flat_garment, const fs::path& dir, const DrapeOptions& o) {
  // The depth it is worn with (the unit rule is the fit's: inferred from the size).
  TriMesh garment = flat_garment;
  const Eigen::RowVector3d lo = garment.V.colwise().minCoeff(), hi = garment.V.colwise().maxCoeff();
  const double unit_m = metres_per_unit(infer_unit_from_extent((hi - lo).maxCoeff()));
  const double depth_m = (hi.z() - lo.z()) * unit_m;
  double worn_m = depth_m;
  if (o.wearable_depth_m > 0 && depth_m > 0 && depth_m < o.wearable_depth_m) {
    const double zc = 0.5 * (lo.z() + hi.z()), s = o.wearable_depth_m / depth_m;
    garment.V.col(2) = (garment.V.col(2).array() - zc) * s + zc;
    garment.N.resize(0, 3);  // no longer the surface's normals
    garment.FN.resize(0, 3);
    worn_m = o.wearable_depth_m;
  }
  body::FitJobOptions fo;
  fo.body = o.body;
  TriMesh body;
  nlohmann::json report;
  report["depth"] = {{"garment_m", depth_m}, {"worn_m", worn_m}};
  report["fit"] = body::fit_garment(garment, "garment.obj", fo, body);
  const double mpu = report["fit"]["units"]["metres_per_unit"].get<double>();

  // The simulator works in metres on the welded garment.
  const WeldResult w = weld_positions(garment.V, garment.F);
  const MatX3d G = w.V * mpu;
  sim::DrapeOptions dop;
  dop.frames = o.frames;
  dop.fps = o.fps;
  dop.cloth.substeps = o.substeps;
  // A short drape (the studio's) keeps half of its frames for gravity: the body grows back over
  // at most the other half (120 frames: the dressing's own 24).
  dop.dressing.frames = std::min(dop.dressing.frames, std::max(1, o.frames / 2));
  Progress progress("drape", o.frames);
  nlohmann::json frames = nlohmann::json::array();
  const sim::DrapeResult dr = sim::drape(G, w.F, body.V * mpu, body.F, {}, dop, [&](int f, const sim::FrameStats& st) {
    frames.push_back({{"mean_strain", st.mean_strain}, {"max_strain", st.max_strain},
                      {"penetrating", st.penetrating}, {"kinetic_energy", st.kinetic_energy}, {"ms", st.ms}});
    progress.update(f, fmt::format("strain mean {:.2f}% max {:.1f}%, {} inside", 100 * st.mean_strain,
                                   100 * st.max_strain, st.penetrating));
  });
  progress.finish("done");
  const sim::FrameStats& st = dr.stats.back();
  const MatX3d& P = dr.positions;
  TriMesh draped = garment;
  for (Eigen::Index i = 0; i < draped.V.rows(); ++i) draped.V.row(i) = P.row(w.map[i]) / mpu;
  write_mesh(draped, dir / "draped.obj");
  MeshWriteOptions wo;
  wo.write_normals = false;
  write_mesh(body, dir / "body.obj", wo);
  fs::create_directories(dir / "renders");
  body::write_fit_picture(draped, body, dir / "renders" / "draped.png", 384);
  report["drape"] = {{"frames", o.frames}, {"fps", o.fps}, {"substeps", o.substeps}, {"final", frames.back()},
                     {"penetrating_fraction", static_cast<double>(st.penetrating) / static_cast<double>(G.rows())},
                     {"dressing", {{"inset_m", dr.dressing_inset}, {"frames", dr.dressing_frames},
                                   {"initially_inside", dr.initially_inside}}},
                     {"per_frame", frames}, {"files", {"draped.obj", "body.obj", "renders/draped.png"}}};
  return report;
}

}  // namespace gg
