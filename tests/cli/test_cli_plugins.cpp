// The generate plug-ins of docs/PLUGINS.md driven with real programs the tests write: text ->
// picture (--image-cmd), captioning (--caption-cmd) and texture enhancement (--enhance-cmd), and
// their failures (non-zero exit, time-out, no output), each one stderr line and no output folder.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "cli/cli_runner.h"
#include "gg/io/image_io.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = gg::test::unique_temp_path("gg_cli_plugins_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const char* kFast = " --iterations 20 --texture-size 64 --config ";

void write_fast_config(const fs::path& p) {
  std::ofstream(p) << R"({"mesh_samples": 800, "guide_samples": 800, "views": 1, "view_size": 64})";
}

fs::path write_script(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  ::chmod(p.c_str(), 0755);
  return p;
}

// A text -> picture program: records its prompt, draws a dress when the prompt says so, else a
// T-shirt (garmentgen's own example-image).
fs::path image_program(const fs::path& d) {
  return write_script(d / "text2image.sh", std::string("#!/bin/sh\nprintf '%s' \"$1\" > \"") +
                                               (d / "prompt_seen.txt").string() +
                                               "\"\ncase \"$1\" in *dress*) k=dress;; *) k=tshirt;; esac\nexec " +
                                               GG_CLI_PATH + " example-image $k --height 200 --out \"$2\"\n");
}

// An "enhancer": writes a pure red PNG of the given size (zlib + struct, no imaging library), and
// appends its prompt to a log.
fs::path red_program(const fs::path& d) {
  return write_script(d / "red.py", std::string(R"(#!/usr/bin/env python3
import struct, sys, zlib
render, mask, prompt, out = sys.argv[1:5]
with open(")") + (d / "enhance_prompts.txt").string() + R"(", "a") as f:
    f.write(prompt + "\n")
w = h = 512
raw = b"".join(b"\x00" + b"\xff\x00\x00" * w for _ in range(h))
def chunk(t, data):
    c = struct.pack(">I", len(data)) + t + data
    return c + struct.pack(">I", zlib.crc32(t + data) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + \
      chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open(out, "wb").write(png)
)");
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

TEST(CliPlugins, PromptBecomesATexturedGarmentThroughImageCmd) {
  const fs::path d = temp_dir("text");
  write_fast_config(d / "fast.json");
  const fs::path prog = image_program(d);
  const CliResult r = run_cli("generate --quiet --prompt \"a long blue dress\" --image-cmd \"" + prog.string() +
                              " {prompt} {out}\"" + kFast + (d / "fast.json").string() + " --out " +
                              (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(slurp(d / "prompt_seen.txt"), "a long blue dress");
  const auto report = nlohmann::json::parse(std::ifstream(d / "out" / "report.json"));
  EXPECT_EQ(report["image_command"].get<std::string>(), prog.string());
  EXPECT_FALSE(report.contains("image_file"));
  EXPECT_EQ(report["prompt"].get<std::string>(), "a long blue dress");
  EXPECT_EQ(report["prompt_source"].get<std::string>(), "--prompt");
  // The picture the program drew went through the pipeline: the sleeveless dress of the library fits it best.
  EXPECT_EQ(report["template"].get<std::string>(), "sleeveless-dress");
  EXPECT_TRUE(fs::exists(d / "out" / "texture.png"));
  EXPECT_TRUE(report.contains("texture"));
  const cv::Mat input = gg::read_image(d / "out" / "input.png");
  EXPECT_EQ(input.rows, 200);
  fs::remove_all(d);
}

TEST(CliPlugins, CaptionIsThePaintersPromptAndEnhanceRecolorsTheAtlas) {
  const fs::path d = temp_dir("caption");
  write_fast_config(d / "fast.json");
  ASSERT_EQ(run_cli("example-image tshirt --height 200 --out " + (d / "photo.png").string()).code, 0);
  const fs::path cap = write_script(d / "caption.sh", "#!/bin/sh\nprintf '  a green\\n cotton   shirt \\n' > \"$2\"\n");
  const fs::path red = red_program(d);
  const std::string common = "generate --quiet --image " + (d / "photo.png").string() + " --template tshirt" +
                             kFast + (d / "fast.json").string();
  const CliResult r = run_cli(common + " --caption-cmd \"" + cap.string() + " {image} {out}\" --enhance-cmd \"" +
                              red.string() + " {render} {mask} {prompt} {out}\" --enhance-views 3 --out " +
                              (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto report = nlohmann::json::parse(std::ifstream(d / "out" / "report.json"));
  EXPECT_EQ(report["prompt"].get<std::string>(), "a green cotton shirt");
  EXPECT_EQ(report["prompt_source"].get<std::string>(), "--caption-cmd " + cap.string());
  // The enhancer ran once per view, with the caption as its prompt.
  const std::string prompts = slurp(d / "enhance_prompts.txt");
  EXPECT_EQ(lines(prompts), 3) << prompts;
  EXPECT_NE(prompts.find("a green cotton shirt, seen from azimuth 120 deg"), std::string::npos) << prompts;
  ASSERT_TRUE(report["texture"].contains("enhance"));
  EXPECT_GT(report["texture"]["enhance"]["enhanced_fraction"].get<double>(), 0.8);
  // Its red views were back-projected: the atlas is now mostly red (the example T-shirt is not).
  const CliResult plain = run_cli(common + " --out " + (d / "plain").string());
  ASSERT_EQ(plain.code, 0) << plain.out;
  const auto red_share = [](const fs::path& png) {
    const cv::Mat t = gg::read_image(png);
    int n = 0, used = 0;
    for (int y = 0; y < t.rows; ++y)
      for (int x = 0; x < t.cols; ++x) {
        const cv::Vec3b c = t.at<cv::Vec3b>(y, x);
        if (int(c[0]) + c[1] + c[2] < 10) continue;  // gutter
        ++used;
        n += c[2] > 200 && c[1] < 60 && c[0] < 60;
      }
    return used ? double(n) / double(used) : 0.0;
  };
  EXPECT_GT(red_share(d / "out" / "texture.png"), 0.5);
  EXPECT_LT(red_share(d / "plain" / "texture.png"), 0.05);
  fs::remove_all(d);
}

TEST(CliPlugins, FailingProgramsAreOneLineAndLeaveNoOutput) {
  const fs::path d = temp_dir("fail");
  write_fast_config(d / "fast.json");
  ASSERT_EQ(run_cli("example-image tshirt --height 200 --out " + (d / "photo.png").string()).code, 0);
  const std::string photo = " --image " + (d / "photo.png").string() + " --template tshirt";
  fs::create_directories(d / "bin");
  const fs::path empty = write_script(d / "bin" / "empty.sh", "#!/bin/sh\nprintf ' \\n' > \"$2\"\n");
  const fs::path junk = write_script(d / "bin" / "junk.sh", "#!/bin/sh\necho junk > \"$2\"\n");
  const fs::path slow = write_script(d / "bin" / "slow.sh", "#!/bin/sh\nsleep 20\n");
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {" --prompt x --image-cmd \"sh -c 'echo no gpu >&2; exit 7' {prompt} {out}\"", "--image-cmd: 'sh' failed (exit 7): no gpu"},
      {" --prompt x --image-timeout 0.5 --image-cmd \"" + slow.string() + " {prompt} {out}\"", "timed out after 0.5 s"},
      {" --prompt x --image-cmd \"" + junk.string() + " {prompt} {out}\"", "--image-cmd: '" + junk.string() + "' wrote an unreadable image"},
      {" --prompt x --image-cmd \"true {prompt} {out}\"", "without writing its image"},
      {photo + " --caption-cmd \"" + empty.string() + " {image} {out}\"", "wrote an empty caption"},
      {photo + " --caption-cmd \"true {image} {out}\"", "without writing its caption"},
      {photo + " --enhance-cmd \"sh -c 'exit 9' {render} {out}\"", "--enhance-cmd: 'sh' failed (exit 9)"},
      {photo + " --enhance-cmd \"" + junk.string() + " {render} {out}\"", "wrote an unreadable image"},
  };
  for (const Case& c : cases) {
    fs::remove_all(d / "out");
    const CliResult r = run_cli("generate --quiet" + c.args + kFast + (d / "fast.json").string() + " --out " +
                                (d / "out").string());
    EXPECT_EQ(r.code, 3) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("garmentgen: error: ", 0), 0u) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.find(".scratch"), std::string::npos) << "names the staging folder: " << r.out;
    EXPECT_EQ(lines(r.out), 1) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d / "out")) << c.args;
  }
  int entries = 0;
  for (const auto& e : fs::directory_iterator(d)) (void)e, ++entries;
  EXPECT_EQ(entries, 3) << "photo, config and bin only: no staging directory left behind";
  fs::remove_all(d);
}

TEST(CliPlugins, ImpossibleCombinationsAreUsageErrors) {
  const fs::path d = temp_dir("usage");
  ASSERT_EQ(run_cli("example-image tshirt --height 200 --out " + (d / "photo.png").string()).code, 0);
  const std::string photo = " --image " + (d / "photo.png").string();
  const std::pair<std::string, std::string> cases[] = {
      {"", "give either --image or --image-cmd"},
      {" --image-cmd \"gen {prompt} {out}\"", "--image-cmd: needs --prompt"},
      {" --prompt x --image-cmd \"gen {promt} {out}\"", "--image-cmd:"},
      {photo + " --caption-cmd \"cap {image} {out}\" --texture-size 0", "--caption-cmd:"},
      {photo + " --enhance-cmd \"enh {render} {out}\" --texture-size 0", "--enhance-cmd:"},
  };
  for (const auto& [args, expect] : cases) {
    const CliResult r = run_cli("generate --quiet" + args + " --out " + (d / "out").string());
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
  fs::remove_all(d);
}

TEST(CliPlugins, EmbedWeightWithoutAnEncoderIsRefused) {
  const fs::path d = temp_dir("embed");
  ASSERT_EQ(run_cli("shape tshirt --edge-length 0.08 --out " + (d / "t.obj").string()).code, 0);
  const CliResult r = run_cli("deform --quiet --template " + (d / "t.obj").string() + " --guide " +
                              (d / "t.obj").string() + " --weight embed=4 --out " + (d / "out").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("garmentgen: error: --weight: weight 'embed' needs an image-encoder model"), std::string::npos)
      << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}
