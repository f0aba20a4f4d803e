// body make / body params / fit as a user runs them: outputs, the parameters honoured, and bad input
// reported as one line with exit code 3 and nothing written.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "gg/io/mesh_io.h"
#include "test_temp_dir.h"

namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_cli_body_" + name);
}

int error_lines(const std::string& out) {
  int n = 0;
  size_t p = 0;
  while ((p = out.find("garmentgen: error: ", p)) != std::string::npos) {
    ++n;
    ++p;
  }
  return n;
}

TEST(CliBody, ParamsJsonListsEveryParameterWithItsRange) {
  const CliResult r = run_cli("body params --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["parameters"].size(), 7u);
  for (const auto& p : j["parameters"]) {
    EXPECT_LE(p["min"].get<double>(), p["default"].get<double>());
    EXPECT_GE(p["max"].get<double>(), p["default"].get<double>());
  }
  EXPECT_EQ(j["joints"].size(), 19u);
}

TEST(CliBody, MakeHonoursHeightAndPose) {
  const fs::path d = temp_dir("make");
  const CliResult r = run_cli("body make --param height=1.85 --pose t --quiet --out " + (d / "b.obj").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const gg::TriMesh m = gg::read_mesh(d / "b.obj");
  EXPECT_NEAR(m.V.col(1).maxCoeff() - m.V.col(1).minCoeff(), 1.85, 0.01);
  // T-pose: the arm span is far wider than the A-pose's.
  EXPECT_GT(m.V.col(0).maxCoeff() - m.V.col(0).minCoeff(), 1.6);
  EXPECT_GE(m.num_faces(), 10000);
  EXPECT_LE(m.num_faces(), 20000);
  fs::remove_all(d);
}

TEST(CliBody, BadInputIsOneLineExitThreeAndWritesNothing) {
  const fs::path d = temp_dir("bad");
  CliResult r = run_cli("body make --param height=4 --out " + (d / "b.obj").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(error_lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("height"), std::string::npos) << r.out;
  r = run_cli("body make --param wingspan=1 --out " + (d / "b.obj").string());
  EXPECT_EQ(r.code, 3) << r.out;
  r = run_cli("body make --pose sitting --out " + (d / "b.obj").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_FALSE(fs::exists(d / "b.obj"));
  // fit: a missing garment, and a corrupt .npz body.
  r = run_cli("fit --garment " + (d / "none.obj").string() + " --out " + (d / "fit").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(error_lines(r.out), 1) << r.out;
  {
    std::ofstream(d / "g.obj") << "v 0 0 0\nv 0.5 0 0\nv 0 0.5 0\nv 0 0 0.5\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";
    std::ofstream(d / "m.npz") << "PK not really a zip";
  }
  r = run_cli("fit --garment " + (d / "g.obj").string() + " --body " + (d / "m.npz").string() + " --out " +
              (d / "fit").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(error_lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("m.npz"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "fit"));
  r = run_cli("fit --garment " + (d / "g.obj").string() + " --units furlong --out " + (d / "fit").string());
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(d / "fit"));
  fs::remove_all(d);
}

}  // namespace
