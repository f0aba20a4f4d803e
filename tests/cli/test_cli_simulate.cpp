// garmentgen simulate and resize as a user runs them: outputs exist, parse and validate; units are
// inferred and kept; UV seams are welded for the simulation and scattered back; bad input fails
// with one line and leaves nothing behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_runner.h"
#include "gg/io/obj.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_cli_sim_" + name);
}

// A 0.6 m sheet, 12 by 12 cells, 5 cm above a 0.25 m sphere, split along x = 0 into two halves
// whose seam vertices are stored twice (as exporters split meshes at UV seams).
gg::TriMesh split_sheet(double scale) {
  gg::TriMesh m = gg::make_grid(0.6, 0.6, 12, 12);
  for (int i = 0; i < m.V.rows(); ++i) {
    const double x = m.V(i, 0), y = m.V(i, 1);
    m.V.row(i) << x, 0.30, -y;
  }
  // Duplicate the seam vertices for the faces on the right of x = 0.
  const int n = static_cast<int>(m.V.rows());
  std::vector<int> dup(n, -1);
  for (int f = 0; f < m.F.rows(); ++f) {
    double cx = 0;
    for (int k = 0; k < 3; ++k) cx += m.V(m.F(f, k), 0) / 3;
    if (cx <= 0) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = m.F(f, k);
      if (std::abs(m.V(v, 0)) > 1e-12 || v >= n) continue;
      if (dup[v] < 0) {
        dup[v] = static_cast<int>(m.V.rows());
        m.V.conservativeResize(m.V.rows() + 1, 3);
        m.V.row(dup[v]) = m.V.row(v);
      }
      m.F(f, k) = dup[v];
    }
  }
  m.V *= scale;
  return m;
}

gg::TriMesh sphere(double scale) {
  gg::TriMesh s = gg::make_icosphere(0.25, 3);
  s.V *= scale;
  return s;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

bool validator_available() {
  const fs::path tools(GG_TOOLS_DIR);
  return fs::exists(tools.parent_path() / "node_modules/gltf-validator/package.json") &&
         std::system("node --version > /dev/null 2>&1") == 0;
}

CliResult validate_glb(const fs::path& glb) {
  return run_shell("node \"" + (fs::path(GG_TOOLS_DIR) / "validate_gltf.mjs").string() + "\" \"" +
                     glb.string() + "\"");
}

}  // namespace

TEST(CliSimulate, WritesDrapedObjGlbStatsAndTurntable) {
  const fs::path d = temp_dir("outputs");
  const gg::TriMesh sheet = split_sheet(1.0);
  gg::write_obj(sheet, d / "sheet.obj");
  gg::write_obj(sphere(1.0), d / "ball.obj");
  const CliResult r = run_cli("simulate --garment " + (d / "sheet.obj").string() + " --body " +
                              (d / "ball.obj").string() + " --out " + (d / "out").string() +
                              " --frames 24 --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;  // --quiet
  for (const char* f : {"draped.obj", "simulation.glb", "stats.json", "turntable.png"}) {
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  }
  const gg::TriMesh draped = gg::read_obj(d / "out/draped.obj");
  ASSERT_EQ(draped.V.rows(), sheet.V.rows());
  EXPECT_EQ(draped.F, sheet.F);
  EXPECT_EQ(draped.FUV, sheet.FUV);
  EXPECT_TRUE(draped.UV.isApprox(sheet.UV));
  // It fell onto the ball, and the split seam stayed closed (welded while simulated).
  EXPECT_LT(draped.V.col(1).minCoeff(), 0.1);
  for (int v = 0; v < sheet.V.rows(); ++v)
    for (int w = v + 1; w < sheet.V.rows(); ++w) {
      if ((sheet.V.row(v) - sheet.V.row(w)).norm() == 0) {
        EXPECT_EQ((draped.V.row(v) - draped.V.row(w)).norm(), 0.0) << v << " " << w;
      }
    }
  const auto j = read_json(d / "out/stats.json");
  EXPECT_EQ(j["frames"].size(), 24u);
  EXPECT_EQ(j["unit"], "m");
  EXPECT_EQ(j["simulated_vertices"].get<int>(), 169);
  for (const char* key : {"mean_strain", "max_strain", "penetrating", "kinetic_energy", "ms",
                          "moving_vertices"}) {
    EXPECT_TRUE(j["frames"][0].contains(key)) << key;
  }
  EXPECT_LT(j["final"]["mean_strain"].get<double>(), 0.03);
  EXPECT_EQ(j["final"]["penetrating"].get<int>(), 0);
  EXPECT_TRUE(j["finite"].get<bool>());
  const cv::Mat pic = cv::imread((d / "out/turntable.png").string());
  EXPECT_FALSE(pic.empty());
  if (validator_available()) {
    const CliResult v = validate_glb(d / "out/simulation.glb");
    EXPECT_EQ(v.code, 0) << v.out;
    EXPECT_NE(v.out.find("numErrors=0"), std::string::npos) << v.out;
  }
}

TEST(CliSimulate, InfersCentimetresAndWritesInTheInputsUnit) {
  const fs::path d = temp_dir("units");
  gg::write_obj(split_sheet(1.0), d / "m.obj");
  gg::write_obj(sphere(1.0), d / "ball_m.obj");
  gg::write_obj(split_sheet(100.0), d / "cm.obj");
  gg::write_obj(sphere(100.0), d / "ball_cm.obj");
  const std::string common = " --frames 6 --quiet";
  ASSERT_EQ(run_cli("simulate --garment " + (d / "m.obj").string() + " --body " +
                    (d / "ball_m.obj").string() + " --out " + (d / "om").string() + common)
                .code,
            0);
  const CliResult r = run_cli("simulate --garment " + (d / "cm.obj").string() + " --body " +
                              (d / "ball_cm.obj").string() + " --out " + (d / "ocm").string() +
                              " --frames 6");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("read as cm (inferred"), std::string::npos) << r.out;
  const auto j = read_json(d / "ocm/stats.json");
  EXPECT_EQ(j["unit"], "cm");
  EXPECT_TRUE(j["unit_inferred"].get<bool>());
  const gg::TriMesh a = gg::read_obj(d / "om/draped.obj"), b = gg::read_obj(d / "ocm/draped.obj");
  ASSERT_EQ(a.V.rows(), b.V.rows());
  EXPECT_LT((a.V * 100.0 - b.V).cwiseAbs().maxCoeff(), 1e-4);  // same drape, centimetres
  EXPECT_GT((a.V - split_sheet(1.0).V).cwiseAbs().maxCoeff(), 0.01);  // and it did move
  // Given explicitly, the unit is used as is: the cm file read as metres is a 60 m sheet.
  ASSERT_EQ(run_cli("simulate --garment " + (d / "cm.obj").string() + " --body " +
                    (d / "ball_cm.obj").string() + " --out " + (d / "given").string() +
                    " --units m --frames 2 --quiet")
                .code,
            0);
  EXPECT_EQ(read_json(d / "given/stats.json")["unit_inferred"].get<bool>(), false);
}

TEST(CliSimulate, UntilStaticStopsAndPinGroupsHold) {
  const fs::path d = temp_dir("static");
  gg::TriMesh skirt = gg::make_skirt_mesh({.edge_length = 0.06});
  gg::write_obj(skirt, d / "skirt.obj");
  gg::write_obj(sphere(1.0), d / "ball.obj");  // far below the skirt's waist
  const CliResult r = run_cli("simulate --garment " + (d / "skirt.obj").string() + " --body " +
                              (d / "ball.obj").string() + " --out " + (d / "out").string() +
                              " --pin waistband --until-static --frames 400 --no-self-collision --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = read_json(d / "out/stats.json");
  EXPECT_TRUE(j["reached_static"].get<bool>());
  EXPECT_LT(j["frames_run"].get<int>(), 400);
  EXPECT_EQ(j["frames"].size(), j["frames_run"].get<std::size_t>());
  EXPECT_GT(j["pinned"].get<int>(), 0);
  EXPECT_LT(j["final"]["moving_vertices"].get<double>(), 0.015 * j["simulated_vertices"].get<int>());
  // The waist did not move; the rest hangs.
  const gg::TriMesh draped = gg::read_obj(d / "out/draped.obj");
  const double top = skirt.V.col(1).maxCoeff();
  for (int i = 0; i < skirt.V.rows(); ++i) {
    if (skirt.V(i, 1) == top) {
      EXPECT_EQ((draped.V.row(i) - skirt.V.row(i)).norm(), 0.0);
    }
  }
}

TEST(CliSimulate, BadInputFailsWithOneLineAndNoOutput) {
  const fs::path d = temp_dir("bad");
  gg::write_obj(split_sheet(1.0), d / "sheet.obj");
  gg::write_obj(sphere(1.0), d / "ball.obj");
  {
    std::ofstream(d / "broken.obj") << "v 0 0 0\nf 1 2 3\n";
    std::ofstream(d / "pins.txt") << "0 1\n99999\n";
  }
  const std::string g = " --garment " + (d / "sheet.obj").string();
  const std::string b = " --body " + (d / "ball.obj").string();
  const std::string out = " --out " + (d / "out").string();
  struct Case {
    std::string args, needle;
    int code;
  };
  const Case cases[] = {
      {" --garment " + (d / "missing.obj").string() + b + out, "missing.obj", 3},
      {" --garment " + (d / "broken.obj").string() + b + out, "broken.obj", 3},
      {g + " --body " + (d / "broken.obj").string() + out, "broken.obj", 3},
      {g + b + out + " --pin shoulders", "unknown pin group 'shoulders'", 3},
      {g + b + out + " --pin " + (d / "pins.txt").string(), "vertex 99999", 3},
      {g + b + out + " --units furlong", "--units", 3},
      {g + b + out + " --frames 0", "frames", 2},
      {g + out, "--body", 2},
  };
  for (const Case& c : cases) {
    const CliResult r = run_cli("simulate" + c.args);
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.args << "\n" << r.out;
    if (c.code == 3) {
      EXPECT_EQ(r.out.rfind("garmentgen: error: ", 0), 0u) << r.out;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    }
    EXPECT_FALSE(fs::exists(d / "out")) << c.args;
  }
}

TEST(CliResize, ScaleAndMeasuresKeepUvsAndTopology) {
  const fs::path d = temp_dir("resize");
  const gg::TriMesh shirt = gg::make_tshirt_mesh({.edge_length = 0.05});
  gg::write_obj(shirt, d / "shirt.obj");
  ASSERT_EQ(run_cli("resize --garment " + (d / "shirt.obj").string() + " --scale 1.1 --out " +
                    (d / "big.obj").string() + " --quiet")
                .code,
            0);
  const gg::TriMesh big = gg::read_obj(d / "big.obj");
  EXPECT_EQ(big.F, shirt.F);
  EXPECT_EQ(big.FUV, shirt.FUV);
  EXPECT_TRUE(big.UV.isApprox(shirt.UV));
  const Eigen::RowVector3d e0 = shirt.V.colwise().maxCoeff() - shirt.V.colwise().minCoeff();
  const Eigen::RowVector3d e1 = big.V.colwise().maxCoeff() - big.V.colwise().minCoeff();
  EXPECT_TRUE(e1.isApprox(1.1 * e0, 1e-9));
  // Per measure: the length becomes 0.8 m (the shirt is 0.7 m), X and Z untouched.
  const CliResult r = run_cli("resize --garment " + (d / "shirt.obj").string() +
                              " --measure length=0.8 --out " + (d / "long.obj").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const gg::TriMesh lng = gg::read_obj(d / "long.obj");
  const Eigen::RowVector3d e2 = lng.V.colwise().maxCoeff() - lng.V.colwise().minCoeff();
  EXPECT_NEAR(e2.y(), 0.8, 1e-9);
  EXPECT_NEAR(e2.x(), e0.x(), 1e-9);
  EXPECT_NEAR(e2.z(), e0.z(), 1e-9);
  // Chest girth: the reported girth after resizing is the target.
  const CliResult c = run_cli("resize --garment " + (d / "shirt.obj").string() +
                              " --measure chest=1.2 --out " + (d / "wide.obj").string());
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("-> 1.200 m, hem"), std::string::npos) << c.out;
  // Usage and bad input.
  EXPECT_EQ(run_cli("resize --garment " + (d / "shirt.obj").string() + " --out " +
                    (d / "x.obj").string()).code, 2);
  EXPECT_EQ(run_cli("resize --garment " + (d / "shirt.obj").string() +
                    " --scale 2 --measure length=1 --out " + (d / "x.obj").string()).code, 2);
  const CliResult bad = run_cli("resize --garment " + (d / "shirt.obj").string() +
                                " --measure elbow=1 --out " + (d / "x.obj").string());
  EXPECT_EQ(bad.code, 3);
  EXPECT_NE(bad.out.find("unknown measure 'elbow'"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(d / "x.obj"));
}
