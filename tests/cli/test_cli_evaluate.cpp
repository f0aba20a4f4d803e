// garmentgen evaluate: the 36-view protocol's numbers behave (identical meshes score 1 / 0, a
// different garment scores worse), the files it writes, the folder table's mean and std, and its
// refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = gg::test::unique_temp_path("gg_cli_eval36_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

const char* kFast = " --view-size 64 --samples 2000 ";

}  // namespace

TEST(CliEvaluate, ThirtySixViewsAndMetricsThatSeparateGoodFromBad) {
  const fs::path d = temp_dir("one");
  ASSERT_EQ(run_cli("shape tshirt --edge-length 0.08 --out " + (d / "tshirt.obj").string()).code, 0);
  ASSERT_EQ(run_cli("shape dress --edge-length 0.08 --out " + (d / "dress.obj").string()).code, 0);
  const std::string t = (d / "tshirt.obj").string();
  CliResult r = run_cli("evaluate --quiet --result " + t + " --guide " + t + " --target " + t + kFast + "--out " +
                        (d / "same").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto same = nlohmann::json::parse(std::ifstream(d / "same" / "metrics.json"));
  ASSERT_EQ(same["views"].size(), 36u);
  EXPECT_DOUBLE_EQ(same["views"][13]["azimuth_deg"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(same["views"][13]["elevation_deg"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(same["views"][35]["elevation_deg"].get<double>(), 30.0);
  const auto& m = same["metrics"];
  EXPECT_DOUBLE_EQ(m["iou_guide_mean"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(m["iou_target_min"].get<double>(), 1.0);
  EXPECT_LT(m["chamfer_target"].get<double>(), 0.04);  // two independent sample sets of one surface
  EXPECT_EQ(m["openings"].get<int>(), 4);
  EXPECT_EQ(m["openings_expected"].get<int>(), 4);
  EXPECT_TRUE(m["openings_kept"].get<bool>());
  EXPECT_GT(m["angle_p01_deg"].get<double>(), 10.0);
  for (int i : {0, 17, 35}) {
    char name[32];
    std::snprintf(name, sizeof name, "views/result_%02d.png", i);
    EXPECT_TRUE(fs::exists(d / "same" / name)) << name;
    std::snprintf(name, sizeof name, "views/target_%02d.png", i);
    EXPECT_TRUE(fs::exists(d / "same" / name)) << name;
  }
  const std::string html = slurp(d / "same" / "index.html");
  EXPECT_EQ(count(html, "views/result_"), 36);
  EXPECT_EQ(count(html, "views/guide_"), 36);
  const std::string csv = slurp(d / "same" / "metrics.csv");
  EXPECT_EQ(count(csv, "\n"), 2) << csv;
  EXPECT_EQ(csv.rfind("result,", 0), 0u) << csv;

  // A dress against the T-shirt: every number moves the right way.
  r = run_cli("evaluate --quiet --result " + (d / "dress.obj").string() + " --target " + t + kFast + "--out " +
              (d / "other").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto other = nlohmann::json::parse(std::ifstream(d / "other" / "metrics.json"))["metrics"];
  EXPECT_LT(other["iou_target_mean"].get<double>(), 0.9);
  EXPECT_GT(other["chamfer_target"].get<double>(), 3 * m["chamfer_target"].get<double>());
  EXPECT_TRUE(other.contains("min_opening_ratio"));
  EXPECT_FALSE(other.contains("iou_guide_mean"));
  EXPECT_FALSE(fs::exists(d / "other" / "views" / "guide_00.png"));
  fs::remove_all(d);
}

TEST(CliEvaluate, FolderOfResultsGivesOneTableWithMeanAndStd) {
  const fs::path d = temp_dir("folder");
  fs::create_directories(d / "runs" / "a");
  fs::create_directories(d / "runs" / "b");
  ASSERT_EQ(run_cli("shape tshirt --edge-length 0.08 --out " + (d / "runs" / "a" / "garment.obj").string()).code, 0);
  ASSERT_EQ(run_cli("shape skirt --edge-length 0.08 --out " + (d / "runs" / "b" / "garment.obj").string()).code, 0);
  // Result folders carry the template's opening count in report.json, as generate writes it.
  std::ofstream(d / "runs" / "a" / "report.json") << R"({"input": {"boundary_loops": {"count": 4}}})";
  std::ofstream(d / "runs" / "b" / "report.json") << R"({"input": {"boundary_loops": {"count": 4}}})";
  fs::copy_file(d / "runs" / "a" / "garment.obj", d / "runs" / "a" / "guide.obj");
  fs::copy_file(d / "runs" / "a" / "garment.obj", d / "runs" / "b" / "guide.obj");
  const CliResult r = run_cli("evaluate --result " + (d / "runs").string() + kFast + "--out " + (d / "ev").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("mean ± std"), std::string::npos) << r.out;
  const auto s = nlohmann::json::parse(std::ifstream(d / "ev" / "summary.json"));
  ASSERT_EQ(s["results"].size(), 2u);
  const double a = s["results"][0]["iou_guide_mean"].get<double>(), b = s["results"][1]["iou_guide_mean"].get<double>();
  EXPECT_DOUBLE_EQ(a, 1.0);  // a's guide is its own mesh
  EXPECT_LT(b, 0.9);
  EXPECT_NEAR(s["summary"]["iou_guide_mean"]["mean"].get<double>(), 0.5 * (a + b), 1e-12);
  EXPECT_NEAR(s["summary"]["iou_guide_mean"]["std"].get<double>(), std::abs(a - b) / std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(s["results"][0]["openings_kept"].get<bool>());
  EXPECT_FALSE(s["results"][1]["openings_kept"].get<bool>());  // a skirt has 2 openings
  EXPECT_NEAR(s["summary"]["openings_kept"]["mean"].get<double>(), 0.5, 1e-12);
  for (const char* f : {"metrics.csv", "index.html", "a/metrics.json", "b/index.html", "b/views/result_35.png"})
    EXPECT_TRUE(fs::exists(d / "ev" / f)) << f;
  EXPECT_EQ(count(slurp(d / "ev" / "metrics.csv"), "\n"), 3);
  fs::remove_all(d);
}

TEST(CliEvaluate, RefusalsAreOneLineAndWriteNothing) {
  const fs::path d = temp_dir("bad");
  ASSERT_EQ(run_cli("shape tshirt --edge-length 0.08 --out " + (d / "t.obj").string()).code, 0);
  fs::create_directories(d / "empty");
  const std::string t = (d / "t.obj").string();
  const std::pair<std::string, int> cases[] = {
#if GG_HAVE_TORCH
      {"--result " + t + " --clip-model m.pt", 3},  // a missing model file: bad input
#else
      {"--result " + t + " --clip-model m.pt", 2},  // built without LibTorch: refused
#endif
      {"--result " + t + " --image x.png", 2},
      {"--result " + (d / "missing.obj").string(), 3},
      {"--result " + (d / "empty").string(), 3},
  };
  for (const auto& [args, code] : cases) {
    const CliResult r = run_cli("evaluate --quiet " + args + " --out " + (d / "out").string());
    EXPECT_EQ(r.code, code) << args << "\n" << r.out;
    EXPECT_EQ(count(r.out, "\n"), 1) << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("garmentgen: error: ", 0), 0u) << r.out;
    EXPECT_FALSE(fs::exists(d / "out")) << args;
  }
  fs::remove_all(d);
}
