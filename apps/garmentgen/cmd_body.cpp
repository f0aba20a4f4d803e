#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "gg/body/body_shape.h"
#include "gg/body/girth.h"
#include "gg/body/parametric_body.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/io/mesh_io.h"

namespace gg::cli {

void register_body(CLI::App& app) {
  auto* body = app.add_subcommand("body", "garmentgen's parametric body: make a body mesh, list parameters");
  body->require_subcommand(1);

  struct MakeArgs {
    std::vector<std::string> params;
    std::string pose = "a", out;
    double edge_scale = 1.0;
  };
  auto a = std::make_shared<MakeArgs>();
  auto* make = body->add_subcommand("make", "Write the body for given shape parameters and pose");
  make->add_option("--param", a->params, "Shape parameter NAME=VALUE in metres (repeatable; see `body params`)");
  make->add_option("--pose", a->pose, "a (A-pose, default), t (T-pose) or a JSON file {joint: [rx, ry, rz] degrees}");
  make->add_option("--edge-scale", a->edge_scale, "Multiplies the target edge length (1: 10-20K faces)")
      ->check(CLI::Range(0.5, 4.0));
  make->add_option("--out", a->out, "Output mesh (.obj, .ply or .glb)")->required();
  make->callback([a] {
    body::BodyShape shape;
    for (const std::string& kv : a->params) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw InvalidInputError("--param " + kv + ": expected NAME=VALUE");
      double v = 0;
      try {
        size_t used = 0;
        v = std::stod(kv.substr(eq + 1), &used);
        if (used != kv.size() - eq - 1) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw InvalidInputError("--param " + kv + ": the value is not a number");
      }
      body::set_shape_parameter(shape, kv.substr(0, eq), v);
    }
    body::BodyMeshOptions mo;
    mo.edge_scale = a->edge_scale;
    const body::ParametricBody pb = body::make_parametric_body(shape, mo);
    const auto pose = body::body_pose(pb.skeleton, a->pose);
    TriMesh m = pb.mesh;
    m.V = body::pose_vertices(pb.mesh.V, pb.skeleton.J, pb.skeleton.parents, pb.W, pose);
    MeshWriteOptions wo;
    wo.write_normals = false;
    write_mesh(m, a->out, wo);
    info("body: {} vertices, {} faces, height {:.3f} m, pose {} -> {}", m.num_vertices(),
         m.num_faces(), m.V.col(1).maxCoeff() - m.V.col(1).minCoeff(), a->pose, a->out);
  });

  auto json = std::make_shared<bool>(false);
  auto* params = body->add_subcommand("params", "List the shape parameters with defaults and ranges, and the joints");
  params->add_flag("--json", *json, "Print one JSON object");
  params->callback([json] {
    const body::BodyShape def;
    nlohmann::json j;
    j["unit"] = "m";
    for (const auto& p : body::shape_parameters()) {
      j["parameters"].push_back({{"name", p.name}, {"default", def.*p.member}, {"min", p.min},
                                 {"max", p.max}, {"description", p.description}});
    }
    const body::BodyImplicit imp(def, {1.0, 1.0, 1.0});
    for (int k = 0; k < imp.skeleton().num_joints(); ++k) {
      const int par = imp.skeleton().parents[static_cast<size_t>(k)];
      j["joints"].push_back({{"name", imp.skeleton().names[static_cast<size_t>(k)]},
                             {"parent", par < 0 ? std::string() : imp.skeleton().names[static_cast<size_t>(par)]}});
    }
    j["poses"] = {"a", "t"};
    if (*json) {
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("%-16s %8s %8s %8s  %s\n", "parameter", "default", "min", "max", "description");
    for (const auto& p : j["parameters"]) {
      std::printf("%-16s %8.3f %8.3f %8.3f  %s\n", p["name"].get<std::string>().c_str(),
                  p["default"].get<double>(), p["min"].get<double>(), p["max"].get<double>(),
                  p["description"].get<std::string>().c_str());
    }
    std::printf("joints:");
    for (const auto& jt : j["joints"]) std::printf(" %s", jt["name"].get<std::string>().c_str());
    std::printf("\nposes: a (rest), t, or a JSON file {\"joint\": [rx, ry, rz] degrees}\n");
  });
}

}  // namespace gg::cli
