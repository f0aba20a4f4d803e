// Upload type sniffing, URL name validation and the options -> generate arguments mapping.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "gg/core/errors.h"
#include "gg/serve/job_store.h"
#include "gg/serve/safe_name.h"
#include "gg/serve/sniff_type.h"
#include "gg/serve/studio_server.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;
using namespace gg::serve;

TEST(ServeSniff, ImagesByContent) {
  EXPECT_EQ(sniff_image(std::string("\x89PNG\r\n\x1a\n....", 12)), "png");
  EXPECT_EQ(sniff_image(std::string("\xff\xd8\xff\xe0....", 8)), "jpeg");
  EXPECT_EQ(sniff_image("GIF89a......"), "");
  EXPECT_EQ(sniff_image("<html><body>not a png</body></html>"), "");
  EXPECT_EQ(sniff_image(std::string("\x89PNG", 4)), "");  // truncated signature
  EXPECT_EQ(sniff_image(""), "");
}

TEST(ServeSniff, MeshesByContent) {
  EXPECT_EQ(sniff_mesh("# a cube\nmtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "obj");
  EXPECT_EQ(sniff_mesh("ply\nformat ascii 1.0\n"), "ply");
  EXPECT_EQ(sniff_mesh(std::string("glTF\x02\0\0\0\0\0\0\0", 12)), "glb");
  EXPECT_EQ(sniff_mesh("hello world\nthis is text\n"), "");
  EXPECT_EQ(sniff_mesh("f 1 2 3\n"), "");                            // no vertices
  EXPECT_EQ(sniff_mesh(std::string("v 0 0 0\n\0\0binary", 16)), "");  // NUL bytes
  EXPECT_EQ(sniff_mesh("<svg>\nv 1 2 3\n"), "");
}

TEST(ServeNames, JobIds) {
  EXPECT_TRUE(is_job_id("0123456789abcdef"));
  EXPECT_FALSE(is_job_id("0123456789ABCDEF"));
  EXPECT_FALSE(is_job_id("0123456789abcde"));
  EXPECT_FALSE(is_job_id("../../etc/passwd"));
  EXPECT_FALSE(is_job_id("0123456789abcdeg"));
}

TEST(ServeNames, OutputNames) {
  EXPECT_TRUE(is_output_name("garment.glb"));
  EXPECT_TRUE(is_output_name("renders/textured.png"));
  for (const char* bad : {"", "..", "../job.json", "renders/../../x", "/etc/passwd", "a//b", "a/b/c",
                          ".hidden", "renders/.x", "a b", "a\\b", "-rf", "x..y", "renders/"}) {
    EXPECT_FALSE(is_output_name(bad)) << bad;
  }
}

TEST(ServeNames, ResolveInsideRefusesLinksOut) {
  const fs::path d = gg::test::unique_temp_path("gg_serve_resolve");
  fs::remove_all(d);
  fs::create_directories(d / "root");
  std::ofstream(d / "root" / "in.txt") << "in";
  std::ofstream(d / "secret.txt") << "secret";
  fs::create_symlink(d / "secret.txt", d / "root" / "link.txt");
  EXPECT_TRUE(resolve_inside(d / "root", "in.txt").has_value());
  EXPECT_FALSE(resolve_inside(d / "root", "link.txt").has_value());
  EXPECT_FALSE(resolve_inside(d / "root", "missing.txt").has_value());
  EXPECT_FALSE(resolve_inside(d / "root", "../secret.txt").has_value());
  fs::create_directories(d / "root" / "dir");
  EXPECT_FALSE(resolve_inside(d / "root", "dir").has_value());  // not a regular file
}

TEST(ServeNames, LoopbackHosts) {
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("127.1.2.3"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_TRUE(is_loopback_host("::1"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(is_loopback_host("192.168.1.2"));
  EXPECT_FALSE(is_loopback_host("evil.example"));
  EXPECT_FALSE(is_loopback_host("127.0.0.1.evil.example"));
}

TEST(ServeOptionsJson, MapsToGenerateArguments) {
  const auto args = generate_arguments(nlohmann::json::parse(
      R"({"iterations": 30, "seed": 7, "texture_size": 128, "weights": {"cd": 2.5}, "sketch": true, "body": "none"})"));
  const std::vector<std::string> want = {"--iterations", "30", "--seed", "7", "--sketch",
                                         "--texture-size", "128", "--weight", "cd=2.5"};
  EXPECT_EQ(args, want);  // nlohmann orders keys alphabetically
  // The body is the default: the job drapes the garment on the built-in body, briefly.
  const std::vector<std::string> body = {"--body", "default", "--drape-frames", std::to_string(gg::serve::kStudioDrapeFrames)};
  EXPECT_EQ(generate_arguments(nlohmann::json::object()), body);
  EXPECT_EQ(generate_arguments(nlohmann::json::parse(R"({"body": "default"})")), body);
  auto with_seed = body;
  with_seed.insert(with_seed.end(), {"--seed", "3"});
  EXPECT_EQ(generate_arguments(nlohmann::json::parse(R"({"seed": 3})")), with_seed);
  EXPECT_TRUE(generate_arguments(nlohmann::json::parse(R"({"body": "none"})")).empty());
}

TEST(ServeOptionsJson, RejectsWhatItWouldIgnore) {
  for (const char* bad : {R"([1, 2])", R"({"iterations": 0})", R"({"iterations": 2.5})",
                          R"({"iterations": "10"})", R"({"texture_size": 8})", R"({"weights": {"nope": 1}})",
                          R"({"weights": {"cd": -1}})", R"({"sketch": 1})", R"({"out": "/tmp/x"})",
                          R"({"guide_cmd": "rm -rf /"})", R"({"body": "/etc/passwd"})", R"({"body": true})"}) {
    EXPECT_THROW(generate_arguments(nlohmann::json::parse(bad)), gg::InvalidInputError) << bad;
  }
}
