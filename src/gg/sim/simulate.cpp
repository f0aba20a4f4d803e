#include "gg/sim/simulate.h"

#include <cmath>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/staging_dir.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/io/obj.h"
#include "gg/mesh/units.h"
#include "gg/mesh/weld.h"
#include "gg/render/pictures.h"
#include "gg/sim/animated_glb.h"

namespace gg::sim {
namespace fs = std::filesystem;

namespace {

nlohmann::json stats_json(int frame, const FrameStats& s, int n) {
  return {{"frame", frame},
          {"mean_strain", s.mean_strain},
          {"max_strain", s.max_strain},
          {"penetrating", s.penetrating},
          {"penetrating_fraction", n > 0 ? double(s.penetrating) / n : 0.0},
          {"kinetic_energy", s.kinetic_energy},
          {"ms", s.ms},
          {"moving_vertices", s.moving_vertices}};
}

}  // namespace

SimulateSummary run_simulate(const SimulateOptions& o) {
  const TriMesh garment = read_mesh(o.garment);
  const TriMesh body = read_mesh(o.body);
  const double longest = (garment.V.colwise().maxCoeff() - garment.V.colwise().minCoeff()).maxCoeff();
  const UnitChoice unit = choose_unit(o.units, longest, "--units");
  const double mpu = metres_per_unit(unit.unit);
  LengthUnit body_unit = unit.unit;
  if (!o.body_units.empty()) {
    const auto u = parse_unit(o.body_units);
    if (!u) {
      throw InvalidInputError(fmt::format("--body-units: '{}' is not a unit (expected m, dm, cm or mm)",
                                          o.body_units));
    }
    body_unit = *u;
  }
  const double body_mpu = metres_per_unit(body_unit);
  SimulateSummary summary;
  summary.body_unit = std::string(unit_name(body_unit));
  summary.unit = std::string(unit_name(unit.unit));
  summary.unit_inferred = unit.inferred;
  // Simulate on welded positions (UV seams must not split the cloth); scatter back at the end.
  const WeldResult wg = weld_positions(garment.V, garment.F);
  const WeldResult wb = weld_positions(body.V, body.F);
  const MatX3d Vm = wg.V * mpu, Bm = wb.V * body_mpu;
  std::vector<int> pins;
  if (!o.pin.empty()) {
    if (fs::exists(o.pin)) {
      for (int i : read_pin_file(o.pin, garment.num_vertices())) pins.push_back(wg.map(i));
      std::sort(pins.begin(), pins.end());
      pins.erase(std::unique(pins.begin(), pins.end()), pins.end());
    } else {
      try {
        pins = pin_group(wg.V, wg.F, o.pin);
      } catch (const InvalidInputError& e) {
        throw InvalidInputError(o.garment.string() + ": " + e.what());
      }
    }
  }
  if (unit.inferred) {
    info("simulate: {} read as {} (inferred from its size, {:.3g} file units; --units to override); "
         "the body is read as {}",
         o.garment.filename().string(), summary.unit, longest, summary.body_unit);
  }
  if (!unit.plausible) {
    warn("simulate: {}: no unit makes its size plausible for a garment; metres assumed",
         o.garment.string());
  }
  // Stage before the long run so that an unusable output directory fails at once.
  StagingDir stage(o.out);
  info("simulate: {} vertices ({} after welding), {} faces, body {} faces, {} pinned, {} frames at "
       "{} fps, {} substeps",
       garment.num_vertices(), wg.V.rows(), garment.num_faces(), body.num_faces(), pins.size(),
       o.drape.frames, o.drape.fps, o.drape.cloth.substeps);
  Progress progress("simulate", o.drape.frames);
  const int n = static_cast<int>(wg.V.rows());
  const DrapeResult r = drape(Vm, wg.F, Bm, wb.F, pins, o.drape, [&](int frame, const FrameStats& s) {
    progress.update(frame, fmt::format("strain mean {:.2f}% max {:.1f}%, inside {}, moving {}, {:.1f} ms",
                                       100 * s.mean_strain, 100 * s.max_strain, s.penetrating,
                                       s.moving_vertices, s.ms));
  });
  const FrameStats& last = r.stats.back();
  progress.finish(fmt::format("{} frames{}, strain mean {:.2f}% max {:.1f}%, {} inside", r.stats.size(),
                              r.reached_static ? fmt::format(" (static at {})", r.static_frame) : "",
                              100 * last.mean_strain, 100 * last.max_strain, last.penetrating));

  stage.run([&] {
    // draped.obj: the input's vertices, UVs and faces in its order, new positions in its unit.
    TriMesh draped = garment;
    for (int i = 0; i < garment.num_vertices(); ++i) {
      draped.V.row(i) = r.positions.row(wg.map(i)) / mpu;
    }
    draped.N.resize(0, 3);  // the input's normals no longer match the draped shape
    draped.FN.resize(0, 3);
    draped.texture_path.clear();
    draped.material_names.clear();
    draped.face_material.resize(0);
    write_obj(draped, stage.path() / "draped.obj");

    // simulation.glb (metres, as glTF requires): garment frames as morph targets, and the body.
    TriMesh anim = garment;
    anim.V = garment.V * mpu;
    std::vector<MatX3d> frames;
    frames.reserve(r.recorded.size());
    for (const MatX3d& X : r.recorded) {
      MatX3d full(garment.num_vertices(), 3);
      for (int i = 0; i < garment.num_vertices(); ++i) full.row(i) = X.row(wg.map(i));
      frames.push_back(std::move(full));
    }
    const double anim_fps = r.recorded_frame.size() > 1
                                ? o.drape.fps / (r.recorded_frame[1] - r.recorded_frame[0])
                                : o.drape.fps;
    write_animated_glb(anim, frames, anim_fps, body.V * body_mpu, body.F, stage.path() / "simulation.glb");

    // turntable.png: garment and body together.
    MatX3d V(r.positions.rows() + Bm.rows(), 3);
    V << r.positions, Bm;
    MatX3i F(wg.F.rows() + wb.F.rows(), 3);
    F << wg.F, (wb.F.array() + static_cast<int>(r.positions.rows())).matrix();
    PictureOptions po;
    po.size = o.picture_size;
    const auto pics = render_turntable(V, F, o.turntable_views, po);
    std::vector<std::string> labels;
    for (int i = 0; i < o.turntable_views; ++i) {
      labels.push_back(fmt::format("azimuth {:.0f}", 360.0 * i / o.turntable_views));
    }
    write_png(make_contact_sheet(pics, labels), stage.path() / "turntable.png");

    nlohmann::json j;
    j["garment"] = o.garment.string();
    j["body"] = o.body.string();
    j["unit"] = summary.unit;
    j["unit_inferred"] = unit.inferred;
    j["body_unit"] = summary.body_unit;
    j["vertices"] = garment.num_vertices();
    j["simulated_vertices"] = n;
    j["faces"] = garment.num_faces();
    j["pinned"] = pins.size();
    j["fps"] = o.drape.fps;
    const ClothParams& c = o.drape.cloth;
    j["params"] = {{"density_kg_m2", c.density},
                   {"stretch_compliance_m_per_N", c.stretch_compliance},
                   {"bend_compliance_per_N_m", c.bend_compliance},
                   {"stretch_limit", c.stretch_limit},
                   {"flat_rest", c.flat_rest},
                   {"air_damping_per_s", c.air_damping},
                   {"gravity_m_s2", {c.gravity.x(), c.gravity.y(), c.gravity.z()}},
                   {"thickness_m", c.thickness},
                   {"friction", c.friction},
                   {"self_collision", c.self_collision},
                   {"substeps", c.substeps},
                   {"stretch_iterations", c.stretch_iterations},
                   {"limit_iterations", c.limit_iterations},
                   {"sdf_cell_m", c.sdf_cell}};
    j["setup_ms"] = r.setup_ms;
    j["dressing"] = {{"frames", r.dressing_frames}, {"inset_m", r.dressing_inset},
                     {"initially_inside", r.initially_inside}};
    j["frames_run"] = r.stats.size();
    j["until_static"] = o.drape.until_static;
    j["reached_static"] = r.reached_static;
    j["static_frame"] = r.reached_static ? nlohmann::json(r.static_frame) : nlohmann::json(nullptr);
    j["finite"] = r.positions.allFinite();
    j["animation_frames"] = r.recorded_frame;
    nlohmann::json frames_j = nlohmann::json::array();
    double total_ms = 0;
    for (std::size_t f = 0; f < r.stats.size(); ++f) {
      frames_j.push_back(stats_json(static_cast<int>(f + 1), r.stats[f], n));
      total_ms += r.stats[f].ms;
    }
    j["mean_ms_per_frame"] = total_ms / r.stats.size();
    j["final"] = stats_json(static_cast<int>(r.stats.size()), last, n);
    j["frames"] = std::move(frames_j);
    write_text_file(stage.path() / "stats.json", j.dump(2) + "\n");
  });
  stage.publish();
  info("simulate: wrote {}/ (draped.obj, simulation.glb, stats.json, turntable.png)", o.out.string());
  summary.vertices = n;
  summary.frames_run = static_cast<int>(r.stats.size());
  summary.reached_static = r.reached_static;
  summary.final = last;
  summary.penetrating_fraction = n > 0 ? double(last.penetrating) / n : 0.0;
  return summary;
}

}  // namespace gg::sim
