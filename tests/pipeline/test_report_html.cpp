// report.html: the viewer bundle and the GLB inlined (works from file://), the overlay on the input
// image, loss terms only in the loss table; and, where Debian's chromium is installed, the page
// loaded headless with its 3D view actually showing the GLB.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "gg/core/atomic_file.h"
#include "gg/io/gltf.h"
#include "gg/mesh/primitives.h"
#include "gg/pipeline/report_html.h"
#include "gg/pipeline/web_viewer.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_report_" + name);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

nlohmann::json sample_report() {
  nlohmann::json r;
  r["image_file"] = "photo.png";
  r["template"] = "tshirt";
  r["loss_terms"] = {{"cd", 0.01}, {"lap", 0.002}, {"total", 0.05}};
  r["config"]["weights"] = {{"cd", 20.0}, {"lap", 5.0}};
  r["input"] = {{"vertices", 100}, {"faces", 180}};
  r["output"] = {{"vertices", 100}, {"faces", 180}};
  r["garment"] = {{"height_m", 0.7}, {"width_m", 0.5}, {"depth_m", 0.2}};
  return r;
}

}  // namespace

TEST(ReportHtml, Base64MatchesRfc4648) {
  EXPECT_EQ(gg::base64_encode(""), "");
  EXPECT_EQ(gg::base64_encode("f"), "Zg==");
  EXPECT_EQ(gg::base64_encode("fo"), "Zm8=");
  EXPECT_EQ(gg::base64_encode("foo"), "Zm9v");
  EXPECT_EQ(gg::base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(gg::base64_encode(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(ReportHtml, InlinesViewerAndGlbAndDrawsTheOverlay) {
  const fs::path d = temp_dir("inline");
  gg::write_glb(gg::make_sphere(0.3, 12, 8), d / "g.glb");
  gg::ReportAssets a;
  a.glb = slurp(d / "g.glb");
  a.input_width = 200;
  a.input_height = 300;
  a.input_scale = 0.5;
  a.outlines = {"10,10 190,10 100,290"};
  a.overlay = true;
  const std::string h = gg::report_html(sample_report(), a);
  ASSERT_FALSE(gg::web_viewer_bundle().empty()) << "the build has no web viewer (node_modules missing: make deps)";
  EXPECT_NE(h.find("GarmentViewer"), std::string::npos);
  EXPECT_NE(h.find(gg::base64_encode(a.glb)), std::string::npos);
  EXPECT_EQ(h.find("src=\"http"), std::string::npos);  // nothing from the network
  EXPECT_NE(h.find("points=\"10,10 190,10 100,290\""), std::string::npos);
  EXPECT_NE(h.find("renders/overlay.png"), std::string::npos);
  EXPECT_NE(h.find("scaled by 0.5"), std::string::npos);
  // The viewer script never closes its element early: exactly one </script> per <script>.
  std::size_t open = 0, close = 0;
  for (std::size_t p = h.find("<script"); p != std::string::npos; p = h.find("<script", p + 1)) ++open;
  for (std::size_t p = h.find("</script>"); p != std::string::npos; p = h.find("</script>", p + 1)) ++close;
  EXPECT_EQ(open, 3u);
  EXPECT_EQ(close, 3u);
  // Loss table: the terms with their weights and the total; nothing else from loss_terms.
  EXPECT_NE(h.find("<tr><th>cd</th><td>0.01</td><td>20</td></tr>"), std::string::npos);
  EXPECT_NE(h.find("<tr><th>total (weighted)</th><td>0.05</td>"), std::string::npos);
  EXPECT_NE(h.find("0.7 m</b> tall"), std::string::npos);
  fs::remove_all(d);
}

// Loads the page in headless chromium (software WebGL) and reads the viewer's status back.
TEST(ReportHtml, ChromiumShowsTheGlbInThe3DView) {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) GTEST_SKIP() << "chromium is not installed";
  const fs::path d = temp_dir("chromium");
  gg::write_glb(gg::make_sphere(0.3, 12, 8), d / "g.glb");
  gg::ReportAssets a;
  a.glb = slurp(d / "g.glb");
  gg::write_text_file(d / "report.html", gg::report_html(sample_report(), a));
  const std::string cmd = "timeout 120 chromium --headless --no-sandbox --disable-gpu --use-angle=swiftshader "
                          "--enable-unsafe-swiftshader --user-data-dir=\"" + (d / "profile").string() +
                          "\" --virtual-time-budget=20000 --dump-dom \"file://" + (d / "report.html").string() +
                          "\" > \"" + (d / "dom.html").string() + "\" 2> /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string dom = slurp(d / "dom.html");
  const std::size_t at = dom.find("id=\"viewer-status\"");
  ASSERT_NE(at, std::string::npos);
  const std::string status = dom.substr(at, 200);
  EXPECT_NE(status.find("data-state=\"loaded\""), std::string::npos) << status;
  // The sphere: 12 x 8 segments, split at its UV seam by glTF.
  EXPECT_NE(status.find("triangles"), std::string::npos) << status;
  EXPECT_NE(status.find("0.600 m tall"), std::string::npos) << status;
  fs::remove_all(d);
}
