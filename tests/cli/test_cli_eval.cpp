// `compare` and `render` as a user runs them: outputs that parse and say the right thing, and bad
// input refused with one line and nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_runner.h"
#include "gg/io/obj.h"
#include "gg/mesh/garment_shapes.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

gg::TriMesh coarse_tshirt() {
  gg::GarmentShapeOptions o;
  o.edge_length = 0.05;
  return gg::make_tshirt_mesh(o);
}

}  // namespace

TEST(CliCompare, JsonAndTextReportsAgree) {
  const gg::test::TempDir d;
  const gg::TriMesh t = coarse_tshirt();
  gg::write_obj(t, d / "real.obj");
  gg::TriMesh wide = t;
  wide.V.col(0) *= 1.6;
  gg::write_obj(wide, d / "wide.obj");

  const CliResult same = run_cli("compare --json " + (d / "real.obj").string() + " " +
                                 (d / "real.obj").string() + " --template " + (d / "wide.obj").string());
  ASSERT_EQ(same.code, 0) << same.out;
  const nlohmann::json j = nlohmann::json::parse(same.out);
  EXPECT_GT(j["iou"].get<double>(), 0.99);
  EXPECT_EQ(j["real_openings"].get<int>(), 4);
  EXPECT_TRUE(j["pass"].get<bool>()) << same.out;
  EXPECT_LT(j["chamfer"]["result"]["mean"].get<double>(), j["chamfer"]["template"]["mean"].get<double>());

  const CliResult text = run_cli("compare " + (d / "wide.obj").string() + " " + (d / "real.obj").string());
  ASSERT_EQ(text.code, 0) << text.out;
  EXPECT_NE(text.out.find("front silhouette IoU"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("[FAIL] iou_ge_0.88"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.substr(text.out.size() - 5), "FAIL\n");
}

TEST(CliCompare, BadInputIsOneLineNamingTheFile) {
  const gg::test::TempDir d;
  gg::write_obj(coarse_tshirt(), d / "real.obj");
  std::ofstream(d / "broken.obj") << "v 0 0 0\nf 1 2 3\n";
  for (const std::string& bad : {(d / "missing.obj").string(), (d / "broken.obj").string()}) {
    for (const std::string& args : {"compare " + bad + " " + (d / "real.obj").string(),
                                    "compare " + (d / "real.obj").string() + " " + bad,
                                    "compare " + (d / "real.obj").string() + " " +
                                        (d / "real.obj").string() + " --guide " + bad}) {
      const CliResult r = run_cli(args);
      EXPECT_EQ(r.code, 3) << args << ": " << r.out;
      EXPECT_EQ(lines(r.out), 1) << args << ": " << r.out;
      EXPECT_NE(r.out.find(bad), std::string::npos) << args << ": " << r.out;
    }
  }
}

TEST(CliRender, WritesEveryViewAndAContactSheet) {
  const gg::test::TempDir d;
  gg::write_obj(coarse_tshirt(), d / "t.obj");
  const CliResult r = run_cli("render --quiet " + (d / "t.obj").string() + " --out " +
                              (d / "pics").string() + " --views 3 --size 64 --wireframe");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (int i = 0; i < 3; ++i) {
    const cv::Mat view = cv::imread((d / "pics" / ("view_0" + std::to_string(i) + ".png")).string());
    ASSERT_FALSE(view.empty()) << i;
    EXPECT_EQ(view.cols, 64);
    EXPECT_EQ(view.rows, 64);
    // The garment is drawn: not every pixel is the background colour of the corner.
    const cv::Vec3b bg = view.at<cv::Vec3b>(0, 0);
    int differing = 0;
    for (int y = 0; y < view.rows; ++y)
      for (int x = 0; x < view.cols; ++x) differing += view.at<cv::Vec3b>(y, x) != bg;
    EXPECT_GT(differing, 64 * 64 / 20) << i;
  }
  EXPECT_FALSE(cv::imread((d / "pics" / "contact_sheet.png").string()).empty());
  EXPECT_FALSE(fs::exists(d / "pics" / "view_03.png"));

  // Rendering again into the same folder replaces its own pictures; a folder of someone else's
  // files is refused and left as it was.
  const CliResult again = run_cli("render --quiet " + (d / "t.obj").string() + " --out " +
                                  (d / "pics").string() + " --views 2 --size 32");
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_FALSE(fs::exists(d / "pics" / "view_02.png"));
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "notes.txt") << "keep";
  const CliResult foreign = run_cli("render --quiet " + (d / "t.obj").string() + " --out " +
                                    (d / "mine").string() + " --views 1 --size 32");
  EXPECT_NE(foreign.code, 0);
  EXPECT_EQ(lines(foreign.out), 1) << foreign.out;
  EXPECT_FALSE(fs::exists(d / "mine" / "view_00.png"));
  EXPECT_TRUE(fs::exists(d / "mine" / "notes.txt"));
}

TEST(CliRender, BadInputLeavesNoOutput) {
  const gg::test::TempDir d;
  std::ofstream(d / "broken.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
  const CliResult r = run_cli("render " + (d / "broken.obj").string() + " --out " + (d / "pics").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("broken.obj"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "pics"));

  const CliResult usage = run_cli("render " + (d / "broken.obj").string() + " --out " +
                                  (d / "pics").string() + " --views 0");
  EXPECT_EQ(usage.code, 2) << usage.out;
  EXPECT_EQ(lines(usage.out), 1) << usage.out;
}
