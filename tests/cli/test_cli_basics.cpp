#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.h"
#include "gg/io/obj.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = gg::test::unique_temp_path("gg_cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Cli, VersionAndHelp) {
  const CliResult v = run_cli("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("garmentgen"), std::string::npos);
  const CliResult h = run_cli("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("inspect"), std::string::npos);
  EXPECT_NE(h.out.find("deform"), std::string::npos);
  EXPECT_EQ(run_cli("inspect --help").code, 0);
  EXPECT_EQ(run_cli("deform --help").code, 0);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_cli("").code, 2);
  EXPECT_EQ(run_cli("no-such-command").code, 2);
  EXPECT_EQ(run_cli("inspect").code, 2);
  EXPECT_EQ(run_cli("deform --template a.obj").code, 2);
}

TEST(Cli, InspectJsonCountsOpenings) {
  const fs::path d = temp_dir("inspect");
  gg::write_obj(gg::make_tshirt_mesh({.edge_length = 0.04}), d / "tshirt.obj");
  gg::write_obj(gg::make_trousers_mesh({.edge_length = 0.04}), d / "trousers.obj");
  gg::write_obj(gg::make_skirt_mesh({.edge_length = 0.04}), d / "skirt.obj");
  const std::pair<const char*, int> cases[] = {{"tshirt", 4}, {"trousers", 3}, {"skirt", 2}};
  for (const auto& [name, openings] : cases) {
    const CliResult r = run_cli("inspect --json " + (d / (std::string(name) + ".obj")).string());
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["boundary_loops"]["count"].get<int>(), openings) << name;
    EXPECT_EQ(j["boundary_loops"]["loops"].size(), std::size_t(openings)) << name;
    EXPECT_EQ(j["components"].get<int>(), 1) << name;
    EXPECT_EQ(j["nonmanifold_edges"].get<int>(), 0) << name;
    EXPECT_EQ(j["self_intersections"].get<int>(), 0) << name;
    for (const char* key : {"vertices", "faces", "uvs", "degenerate_faces", "min_angle_deg",
                            "angle_p01_deg", "edge_cv"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
  }
  fs::remove_all(d);
}

TEST(Cli, BadInputExitsThreeWithOneLineNamingTheFile) {
  const fs::path d = temp_dir("bad");
  {
    std::ofstream(d / "garbage.obj", std::ios::binary) << std::string("\x01\x02\x00\xff\xfe", 5);
    std::ofstream(d / "range.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
    std::ofstream(d / "nan.obj") << "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
    std::ofstream(d / "empty.obj") << "";
    std::ofstream(d / "mesh.stl") << "solid x\n";
    std::ofstream(d / "trunc.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                                      "property float x\nproperty float y\nproperty float z\n"
                                      "element face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n\x01\x02";
  }
  for (const char* name : {"missing.obj", "garbage.obj", "range.obj", "nan.obj", "empty.obj",
                           "mesh.stl", "trunc.ply"}) {
    const std::string path = (d / name).string();
    const CliResult r = run_cli("inspect " + path);
    EXPECT_EQ(r.code, 3) << name << ": " << r.out;
    EXPECT_NE(r.out.find(path), std::string::npos) << name << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << name << ": " << r.out;
  }
  fs::remove_all(d);
}

TEST(Cli, WarningsBeforeAnErrorAreNotPrintedAndPrintAtTheEndOnSuccess) {
  const fs::path d = temp_dir("held");
  // Both files name a material library that does not exist (as artist exports often do); the
  // second then fails on a face index.
  std::ofstream(d / "good.obj") << "mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(d / "bad.obj") << "mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  const CliResult bad = run_cli("inspect " + (d / "bad.obj").string());
  EXPECT_EQ(bad.code, 3) << bad.out;
  EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 1) << bad.out;
  EXPECT_EQ(bad.out.rfind("garmentgen: error: ", 0), 0u) << bad.out;

  const CliResult good = run_cli("inspect " + (d / "good.obj").string());
  EXPECT_EQ(good.code, 0) << good.out;
  const std::size_t w = good.out.find("warning: " + (d / "good.obj").string() + ": cannot read material library");
  ASSERT_NE(w, std::string::npos) << good.out;
  EXPECT_EQ(good.out.find("warning:", w + 1), std::string::npos) << "printed once: " << good.out;

  const CliResult quiet = run_cli("inspect --quiet " + (d / "good.obj").string());
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.out.find("warning:"), std::string::npos) << quiet.out;
  fs::remove_all(d);
}

TEST(Cli, DeformWritesOutputsInTemplateLayout) {
  const fs::path d = temp_dir("deform");
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 16, 6);
  gg::write_obj(tube, d / "tube.obj");
  gg::write_obj(gg::make_loft({{-0.5, 0.3, 0.3}, {0.0, 0.5, 0.4}, {0.5, 0.3, 0.3}}, 24, 3),
                d / "guide.obj");
  {
    std::ofstream(d / "config.json") << R"({"mesh_samples": 500, "guide_samples": 500,
                                           "views": 1, "view_size": 32})";
  }
  const CliResult r = run_cli("deform --quiet --template " + (d / "tube.obj").string() +
                              " --guide " + (d / "guide.obj").string() + " --out " +
                              (d / "out").string() + " --iterations 20 --config " +
                              (d / "config.json").string() + " --weight lap=2 --seed 3");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << "--quiet prints nothing: " << r.out;
  for (const char* f : {"garment.obj", "report.json", "loss.svg"}) EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  const auto report = nlohmann::json::parse(std::ifstream(d / "out" / "report.json"));
  EXPECT_EQ(report["iterations_run"].get<int>(), 20);
  EXPECT_EQ(report["config"]["weights"]["lap"].get<double>(), 2.0);
  EXPECT_EQ(report["config"]["seed"].get<int>(), 3);
  EXPECT_EQ(report["input"]["boundary_loops"]["count"].get<int>(), 2);
  EXPECT_EQ(report["output"]["boundary_loops"]["count"].get<int>(), 2);
  EXPECT_TRUE(report.contains("stop_reason"));
  EXPECT_TRUE(report["timings_s"].contains("total"));
  EXPECT_EQ(report["output"]["vertices"].get<int>(), tube.num_vertices());
  EXPECT_EQ(report["output"]["uvs"].get<int>(), int(tube.UV.rows()));

  // A built-in template by name.
  const CliResult named = run_cli("deform --quiet --template tshirt --guide " + (d / "guide.obj").string() +
                                  " --iterations 3 --config " + (d / "config.json").string() +
                                  " --format glb,usda,ply --out " + (d / "named").string());
  ASSERT_EQ(named.code, 0) << named.out;
  const auto named_report = nlohmann::json::parse(std::ifstream(d / "named" / "report.json"));
  EXPECT_EQ(named_report["input"]["boundary_loops"]["count"].get<int>(), 4);
  // --format chooses the mesh files; the report says the units and names its inputs both ways.
  for (const char* f : {"garment.glb", "garment.usda", "garment.ply"}) EXPECT_TRUE(fs::exists(d / "named" / f)) << f;
  EXPECT_FALSE(fs::exists(d / "named" / "garment.obj"));
  EXPECT_EQ(named_report["units"], "guide");
  EXPECT_EQ(named_report["template"], "tshirt");
  EXPECT_TRUE(fs::path(named_report["guide_file_absolute"].get<std::string>()).is_absolute());
  EXPECT_EQ(report["template_file"], (d / "tube.obj").string());
  EXPECT_TRUE(report.contains("version"));
  const CliResult bad_format = run_cli("deform --template tshirt --guide " + (d / "guide.obj").string() +
                                       " --format obj,stl --out " + (d / "out3").string());
  EXPECT_EQ(bad_format.code, 2) << bad_format.out;
  EXPECT_NE(bad_format.out.find("stl"), std::string::npos) << bad_format.out;
  EXPECT_FALSE(fs::exists(d / "out3"));

  const CliResult bad = run_cli("deform --template " + (d / "tube.obj").string() + " --guide " +
                                (d / "guide.obj").string() + " --out " + (d / "out2").string() +
                                " --weight nope=1");
  EXPECT_EQ(bad.code, 2) << bad.out;  // a usage error, found while parsing
  EXPECT_NE(bad.out.find("nope"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "out2"));
  fs::remove_all(d);
}
