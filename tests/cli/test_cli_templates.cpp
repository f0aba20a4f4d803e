// templates list / make / pattern as a user runs them: the JSON listing, the files written, and
// bad names, parameters and values reported as one line with the documented exit code and no
// output file (an existing file left as it was).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/boundary_loops.h"
#include "test_temp_dir.h"

namespace {
namespace fs = std::filesystem;

int error_lines(const std::string& out) {
  int n = 0;
  for (std::size_t p = 0; (p = out.find("garmentgen: error: ", p)) != std::string::npos; ++p) ++n;
  return n;
}

int lines(const std::string& out) {
  int n = 0;
  for (char c : out) n += c == '\n';
  return n;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(CliTemplates, ListJsonHasEveryGarmentWithDefaultsAndRanges) {
  const CliResult r = run_cli("templates list --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  EXPECT_GE(j.size(), 12u);
  bool tshirt = false;
  for (const auto& g : j) {
    EXPECT_FALSE(g["name"].get<std::string>().empty());
    EXPECT_FALSE(g["kind"].get<std::string>().empty());
    EXPECT_GE(g["openings"].get<int>(), 2);
    ASSERT_FALSE(g["parameters"].empty()) << g["name"];
    for (const auto& p : g["parameters"]) {
      EXPECT_LE(p["min"].get<double>(), p["default"].get<double>()) << g["name"] << " " << p["name"];
      EXPECT_LE(p["default"].get<double>(), p["max"].get<double>()) << g["name"] << " " << p["name"];
    }
    if (g["name"] == "t-shirt") tshirt = g["openings"] == 4 && g["kind"] == "top";
  }
  EXPECT_TRUE(tshirt);
}

TEST(CliTemplates, MakeWritesTheGarmentWithItsParameters) {
  const fs::path d = gg::test::fresh_temp_dir("gg_cli_templates_make");
  const CliResult a = run_cli("templates make shorts --particle-distance 4 --quiet --out " + (d / "a.obj").string());
  ASSERT_EQ(a.code, 0) << a.out;
  EXPECT_TRUE(a.out.empty()) << a.out;
  const CliResult b = run_cli("templates make shorts --param length=58 --particle-distance 4 --quiet --out " +
                              (d / "b.glb").string());
  ASSERT_EQ(b.code, 0) << b.out;
  const gg::TriMesh ma = gg::read_mesh(d / "a.obj"), mb = gg::read_mesh(d / "b.glb");
  EXPECT_TRUE(ma.has_uvs());
  EXPECT_EQ(gg::boundary_loops(ma.V, ma.F).size(), 3u);
  // Default length 45 cm against 58 cm.
  EXPECT_NEAR(ma.V.col(1).maxCoeff() - ma.V.col(1).minCoeff(), 0.45, 0.04);
  EXPECT_NEAR(mb.V.col(1).maxCoeff() - mb.V.col(1).minCoeff(), 0.58, 0.04);
  fs::remove_all(d);
}

TEST(CliTemplates, PatternWritesSvgAndJson) {
  const fs::path d = gg::test::fresh_temp_dir("gg_cli_templates_pattern");
  ASSERT_EQ(run_cli("templates pattern tank --quiet --out " + (d / "p.svg").string()).code, 0);
  const std::string svg = read_all(d / "p.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  ASSERT_EQ(run_cli("templates pattern tank --param strap=7 --quiet --out " + (d / "p.json").string()).code, 0);
  const auto j = nlohmann::json::parse(read_all(d / "p.json"));
  EXPECT_EQ(j["panels"].size(), 2u);
  // The written pattern is a valid pattern file: make accepts it.
  const CliResult r = run_cli("templates make " + (d / "p.json").string() + " --particle-distance 4 --quiet --out " +
                              (d / "p.obj").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(d / "p.obj"));
  fs::remove_all(d);
}

TEST(CliTemplates, BadNamesParametersAndValuesAreOneLineAndWriteNothing) {
  const fs::path d = gg::test::fresh_temp_dir("gg_cli_templates_bad");
  std::ofstream(d / "bad.json") << R"({"name": "x", "units": "cm", "panels": [{"name": "front", "edges": [)"
                                   R"({"label": "a", "type": "line", "start": [0, 0]},)"
                                   R"({"label": "b", "type": "cubic", "start": [10, 0], "control": [[5, 5]]}]}]})";
  std::ofstream(d / "keep.obj") << "user file\n";
  struct Case {
    std::string args;
    int code;
    std::string says;  // a word the error line must contain
  };
  const std::vector<Case> cases = {
      {"templates make cape --out OUT.obj", 2, "cape"},
      {"templates make t-shirt --param wingspan=3 --out OUT.obj", 2, "wingspan"},
      {"templates make t-shirt --param chest=10 --out OUT.obj", 2, "range"},
      {"templates make t-shirt --param chest=wide --out OUT.obj", 2, "number"},
      {"templates make t-shirt --param chest --out OUT.obj", 2, "NAME=VALUE"},
      {"templates make t-shirt --particle-distance 0.1 --out OUT.obj", 2, "particle"},
      {"templates make t-shirt --out OUT.stl", 2, "obj"},
      {"templates make bad.json --out OUT.obj", 3, "edge"},
      {"templates pattern cape --out OUT.svg", 2, "cape"},
      {"templates pattern poncho --param width=500 --out OUT.svg", 2, "range"},
      {"templates pattern poncho --out OUT.png", 2, "svg"},
      {"templates make t-shirt --param chest=10 --out keep.obj", 2, "range"},
  };
  for (const Case& c : cases) {
    std::string args = c.args;
    for (std::size_t p; (p = args.find("OUT")) != std::string::npos;) args.replace(p, 3, (d / "out").string());
    for (const char* f : {"bad.json", "keep.obj"})
      if (const std::size_t p = args.find(f); p != std::string::npos) args.replace(p, std::strlen(f), (d / f).string());
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.code, c.code) << args << "\n" << r.out;
    EXPECT_EQ(error_lines(r.out), 1) << args << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << args << "\n" << r.out;
  }
  // Nothing written; the user's file untouched.
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(d)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"bad.json", "keep.obj"}));
  EXPECT_EQ(read_all(d / "keep.obj"), "user file\n");
  fs::remove_all(d);
}

}  // namespace
