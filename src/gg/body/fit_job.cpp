#include "gg/body/fit_job.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include "gg/body/body_shape.h"
#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/staging_dir.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/units.h"
#include "gg/mesh/weld.h"
#include "gg/render/pictures.h"

namespace gg::body {
namespace fs = std::filesystem;
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

nlohmann::json measure_json(const FitMeasure& m) {
  return {{"mean_distance_m", m.mean_distance}, {"median_distance_m", m.median_distance},
          {"p90_distance_m", m.p90_distance}, {"penetrating_vertices", m.penetrating},
          {"penetrating_fraction", m.penetrating_fraction}};
}

}  // namespace

void write_fit_picture(const TriMesh& garment, const TriMesh& body, const fs::path& png, int size) {
  MatX3d V(garment.V.rows() + body.V.rows(), 3);
  V << garment.V, body.V;
  MatX3i F(garment.F.rows() + body.F.rows(), 3);
  F << garment.F, (body.F.array() + static_cast<int>(garment.V.rows())).matrix();
  PictureOptions po;
  po.size = size;
  po.elevation_deg = 10.0;
  const auto views = render_turntable(V, F, 4, po);
  const cv::Mat sheet = make_contact_sheet(views, {"front", "left", "back", "right"}, 4);
  write_png(sheet, png);
}

nlohmann::json fit_garment(const TriMesh& garment, const std::string& garment_name, const FitJobOptions& o,
                           TriMesh& body_out) {
  const WeldResult w = weld_positions(garment.V, garment.F);
  const Eigen::Vector3d ext = w.V.colwise().maxCoeff() - w.V.colwise().minCoeff();
  const UnitChoice unit = choose_unit(o.units, ext.maxCoeff(), "--units");
  const double mpu = metres_per_unit(unit.unit);
  const MatX3d G = w.V * mpu;
  const auto body = load_body(o.body, o.body_units);

  FitOptions fo = o.fit;
  Progress progress("fit", o.fit.rigid_iterations + 2 * o.fit.pose_shape_iterations + o.fit.penetration_iterations);
  int offset = 0;
  std::string last_stage;
  int last_total = 0;
  fo.progress = [&](const std::string& stage, int it, int total, double energy) {
    if (stage != last_stage) {
      offset += last_total;
      last_stage = stage;
      last_total = total;
    }
    progress.update(offset + it, fmt::format("{} {}/{} energy {:.3e}", stage, it, total, energy));
  };
  const FitResult r = fit_body(*body, G, w.F, fo);
  const FitMeasure fin = r.stages.back().after;
  progress.finish(fmt::format("mean distance {:.1f} mm, {} garment vertices inside", 1000 * fin.mean_distance,
                              fin.penetrating));

  body_out = TriMesh{};
  body_out.V = r.V / mpu;
  body_out.F = r.F;

  nlohmann::json j;
  j["garment"] = {{"file", garment_name}, {"vertices", garment.V.rows()}, {"welded_vertices", w.V.rows()},
                  {"faces", garment.F.rows()}};
  j["units"] = {{"unit", std::string(unit_name(unit.unit))}, {"inferred", unit.inferred},
                {"plausible", unit.plausible}, {"metres_per_unit", mpu}};
  j["body"] = {{"source", o.body}, {"kind", body->kind()}, {"vertices", r.V.rows()}, {"faces", r.F.rows()},
               {"file", "body.obj"}, {"frame", "garment's frame and units"}};
  j["options"] = {{"margin_m", o.fit.margin}, {"robust_scale_m", o.fit.robust_scale},
                  {"fit_pose", o.fit.fit_pose}, {"fit_shape", o.fit.fit_shape},
                  {"penetration_weight", o.fit.penetration_weight}, {"sleeve_weight", o.fit.sleeve_weight}};
  for (const FitStage& s : r.stages) {
    j["stages"].push_back({{"name", s.name}, {"iterations", s.iterations}, {"seconds", s.seconds},
                           {"energy_before", s.energy_before}, {"energy_after", s.energy_after},
                           {"before", measure_json(s.before)}, {"after", measure_json(s.after)}});
  }
  const Eigen::AngleAxisd aa(r.R);
  nlohmann::json p;
  p["scale"] = r.scale;
  p["rotation_axis_angle_deg"] = {aa.axis().x() * aa.angle() * kDeg, aa.axis().y() * aa.angle() * kDeg,
                                  aa.axis().z() * aa.angle() * kDeg};
  p["translation_m"] = {r.t.x(), r.t.y(), r.t.z()};
  const auto names = body->shape_names();
  for (size_t k = 0; k < names.size(); ++k) p["shape"][names[k]] = r.shape[static_cast<Eigen::Index>(k)];
  if (body->kind() == "parametric") {
    // Shape parameters are those of the unscaled body; in the garment's frame every length is
    // multiplied by the scale.
    const BodyShape def;
    p["effective_height_m"] = r.scale * def.height;
    for (size_t k = 0; k < names.size(); ++k) {
      p["effective_shape_m"][names[k]] = r.scale * r.shape[static_cast<Eigen::Index>(k)];
    }
  }
  const Skeleton& sk = body->skeleton();
  for (int jn = 0; jn < sk.num_joints(); ++jn) {
    const Eigen::Vector3d& q = r.pose[static_cast<size_t>(jn)];
    if (q.norm() > 0) p["pose_axis_angle_deg"][sk.names[static_cast<size_t>(jn)]] = {q.x() * kDeg, q.y() * kDeg, q.z() * kDeg};
  }
  j["parameters"] = p;
  j["placement"] = r.placement;
  j["sleeves"] = nlohmann::json::array();
  for (const auto& sf : r.sleeves) {
    // The opening's centre in the garment's frame and units; distances in metres.
    j["sleeves"].push_back({{"side", sf.side},
                            {"opening_centre", {sf.centre.x() / mpu, sf.centre.y() / mpu, sf.centre.z() / mpu}},
                            {"axis_distance_before_m", sf.distance_before},
                            {"axis_distance_after_m", sf.distance_after}});
  }
  return j;
}

nlohmann::json run_fit_job(const FitJobOptions& o) {
  const TriMesh garment = read_mesh(o.garment);
  TriMesh body;
  nlohmann::json j = fit_garment(garment, o.garment.string(), o, body);
  StagingDir stage(o.out);
  MeshWriteOptions wo;
  wo.write_normals = false;
  write_mesh(body, stage.path() / "body.obj", wo);
  if (o.picture) {
    write_fit_picture(garment, body, stage.path() / "fit.png", o.picture_size);
    j["picture"] = "fit.png";
  }
  write_text_file(stage.path() / "report.json", j.dump(2) + "\n");
  stage.publish();
  return j;
}

}  // namespace gg::body
