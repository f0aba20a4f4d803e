#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include <opencv2/core.hpp>

#include "gg/core/errors.h"
#include "gg/io/gltf.h"
#include "gg/mesh/primitives.h"
#include "io/io_test_util.h"

namespace fs = std::filesystem;
using gg::test::TempDir;
using gg::test::write_bytes;

namespace {

gg::TriMesh sphere_with_normals() {
  gg::TriMesh m = gg::make_sphere(1.5, 12, 8);
  m.N = m.V.rowwise().normalized();
  m.FN = m.F;
  return m;
}

cv::Mat test_texture() {
  cv::Mat img(16, 24, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 10, y * 15, 77);
  return img;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) | static_cast<unsigned char>(in[i + 2]);
    for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace

TEST(Gltf, GlbRoundTripSplitsOnlyAtSeams) {
  TempDir dir;
  const gg::TriMesh m = sphere_with_normals();
  gg::write_glb(m, dir / "s.glb");
  const gg::TriMesh r = gg::read_gltf(dir / "s.glb");
  // The glTF vertex count (one UV per glTF vertex) is the number of distinct (position, uv,
  // normal) corners; _GARMENT_VERTEX welds them back to the written vertices exactly.
  std::set<std::tuple<int, int, int>> corners;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) corners.insert({m.F(f, k), m.FUV(f, k), m.FN(f, k)});
  EXPECT_EQ(r.UV.rows(), static_cast<Eigen::Index>(corners.size()));
  EXPECT_GT(r.UV.rows(), m.num_vertices());  // the sphere has a UV seam
  ASSERT_EQ(r.num_vertices(), m.num_vertices());
  EXPECT_EQ(r.F, m.F);
  EXPECT_LT((r.V - m.V).cwiseAbs().maxCoeff(), 1e-6);
  ASSERT_EQ(r.num_faces(), m.num_faces());
  ASSERT_TRUE(r.has_uvs());
  ASSERT_TRUE(r.has_normals());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT((r.V.row(r.F(f, k)) - m.V.row(m.F(f, k))).norm(), 1e-6);
      // V flipped on write and flipped back on read.
      EXPECT_LT((r.UV.row(r.FUV(f, k)) - m.UV.row(m.FUV(f, k))).norm(), 1e-6);
      EXPECT_LT((r.N.row(r.FN(f, k)) - m.N.row(m.FN(f, k))).norm(), 1e-6);
    }
  }
  EXPECT_EQ(r.material_names, std::vector<std::string>{"garment"});
}

TEST(Gltf, EmbedsTextureLosslessly) {
  TempDir dir;
  const cv::Mat tex = test_texture();
  gg::GlbWriteOptions opt;
  opt.texture = tex;
  gg::write_glb(gg::make_grid(1, 1, 3, 3), dir / "t.glb", opt);
  const cv::Mat back = gg::read_gltf_base_color(dir / "t.glb");
  ASSERT_EQ(back.size(), tex.size());
  ASSERT_EQ(back.type(), tex.type());
  EXPECT_EQ(cv::norm(back, tex, cv::NORM_INF), 0.0);
  EXPECT_TRUE(gg::read_gltf(dir / "t.glb").texture_path.empty());  // embedded, no file
  EXPECT_TRUE(gg::read_gltf_base_color(dir / "t.glb").data != nullptr);
}

TEST(Gltf, ReadsGltfWithTransformsAndIndexTypes) {
  TempDir dir;
  // Buffer: 3 float positions, then 3 ubyte indices (+1 pad byte).
  std::string buf;
  const float P[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  buf.append(reinterpret_cast<const char*>(P), sizeof(P));
  buf += std::string("\x00\x01\x02\x00", 4);
  const std::string json = R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"translation": [1, 2, 3], "scale": [2, 2, 2], "children": [1], "mesh": 0},
              {"matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "mesh": 1}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]},
               {"primitives": [{"attributes": {"POSITION": 0}}]}],
    "buffers": [{"byteLength": 40, "uri": "data:application/octet-stream;base64,)" +
                           base64(buf) + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 3}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0,0,0], "max": [1,1,0]},
                  {"bufferView": 1, "componentType": 5121, "count": 3, "type": "SCALAR"}]
  })";
  write_bytes(dir / "t.gltf", json);
  const gg::TriMesh m = gg::read_gltf(dir / "t.gltf");
  ASSERT_EQ(m.num_vertices(), 6);
  ASSERT_EQ(m.num_faces(), 2);
  EXPECT_LT((m.V.row(1) - Eigen::RowVector3d(3, 2, 3)).norm(), 1e-12);  // T * S * p
  // Child: parent * mirror in x; the winding is flipped to keep the triangle front-facing.
  EXPECT_LT((m.V.row(4) - Eigen::RowVector3d(-1, 2, 3)).norm(), 1e-12);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(3, 5, 4));
  EXPECT_EQ(m.group_names.size(), 2u);
}

TEST(Gltf, BadInputNamesTheFile) {
  TempDir dir;
  GG_EXPECT_THROW_MSG(gg::read_gltf(dir / "none.glb"), gg::IoError, "none.glb");
  write_bytes(dir / "junk.glb", std::string("glTF\x02\x00\x00\x00garbage", 15));
  GG_EXPECT_THROW_MSG(gg::read_gltf(dir / "junk.glb"), gg::InvalidInputError, "junk.glb");
  write_bytes(dir / "junk.gltf", "{ not json");
  GG_EXPECT_THROW_MSG(gg::read_gltf(dir / "junk.gltf"), gg::InvalidInputError, "junk.gltf");
  // An accessor reaching past its buffer view.
  write_bytes(dir / "oob.gltf", R"({"asset": {"version": "2.0"},
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "buffers": [{"byteLength": 12, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}],
    "bufferViews": [{"buffer": 0, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}]})");
  GG_EXPECT_THROW_MSG(gg::read_gltf(dir / "oob.gltf"), gg::InvalidInputError, "oob.gltf");
}

// Runs the Khronos glTF validator (tools/validate_gltf.mjs, node + npm gltf-validator).
TEST(Gltf, WrittenGlbPassesKhronosValidator) {
  const fs::path tools = fs::path(GG_SOURCE_DIR) / "tools";
  // CI must fail, not skip, when the validator is missing: `make deps` installs it.
  ASSERT_TRUE(fs::exists(fs::path(GG_SOURCE_DIR) / "node_modules/gltf-validator/package.json"))
      << "gltf-validator is not installed in " << GG_SOURCE_DIR << "/node_modules (run `make deps`)";
  ASSERT_EQ(std::system("node --version > /dev/null 2>&1"), 0) << "node is not on PATH (run `make deps`)";
  TempDir dir;
  gg::GlbWriteOptions opt;
  opt.texture = test_texture();
  gg::write_glb(sphere_with_normals(), dir / "v.glb", opt);
  gg::write_glb(gg::make_icosphere(1.0, 1), dir / "plain.glb");  // no texture, no normals
  for (const char* name : {"v.glb", "plain.glb"}) {
    const std::string cmd = "node \"" + (tools / "validate_gltf.mjs").string() + "\" \"" +
                            (dir / name).string() + "\" 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char line[512];
    while (fgets(line, sizeof(line), pipe)) out += line;
    const int status = pclose(pipe);
    EXPECT_EQ(status, 0) << out;
    EXPECT_NE(out.find("numErrors=0"), std::string::npos) << out;
    EXPECT_NE(out.find("numWarnings=0"), std::string::npos) << out;
  }
}

TEST(Gltf, GarmentVertexWeldsSplitPositionsAndCarriesExtras) {
  TempDir dir;
  // Two triangles sharing an edge whose two positions are stored twice (an exporter's seam): the
  // vertex index maps 3 -> 1 and 4 -> 2, so the reader welds the seam shut.
  gg::TriMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 4, 3, 5;
  gg::GlbWriteOptions opt;
  opt.vertex_index.resize(6);
  opt.vertex_index << 0, 1, 2, 3, 1, 2;
  opt.mesh_extras = {{"openings", {{{"name", "top"}, {"vertices", {0, 1}}}}}};
  opt.scene_name = "my scene";
  gg::write_glb(m, dir / "w.glb", opt);
  const gg::TriMesh r = gg::read_gltf(dir / "w.glb");
  ASSERT_EQ(r.num_vertices(), 4);
  EXPECT_EQ(r.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(r.F.row(1), Eigen::RowVector3i(1, 3, 2));
  EXPECT_EQ(r.V.row(3), Eigen::RowVector3d(1, 1, 0));
  const std::string bytes = [&] {
    std::ifstream in(dir / "w.glb", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_NE(bytes.find("\"_GARMENT_VERTEX\""), std::string::npos);
  EXPECT_NE(bytes.find("\"openings\""), std::string::npos);
  EXPECT_NE(bytes.find("\"my scene\""), std::string::npos);
  // A vertex index that joins two different positions is refused on read.
  opt.vertex_index << 0, 1, 2, 3, 2, 1;
  gg::write_glb(m, dir / "bad.glb", opt);
  EXPECT_THROW(gg::read_gltf(dir / "bad.glb"), gg::InvalidInputError);
}

// URIs: only data: and relative paths inside the glTF's folder are read. Every other reference is
// refused before the file is touched: the "secret" here is a FIFO, which would block any reader
// that opened it, so a run that returns at all did not open it.
TEST(Gltf, RefusesUrisOutsideItsFolderWithoutTouchingThem) {
  TempDir dir;
  fs::create_directories(dir / "model");
  ASSERT_EQ(mkfifo((dir / "secret.bin").c_str(), 0644), 0);
  const fs::path secret = dir / "secret.bin";
  const std::string tail = R"(", "byteLength": 36}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]})";
  const std::string head = R"({"asset": {"version": "2.0"}, "buffers": [{"uri": ")";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {secret.string(), "an absolute path"},
      {"../secret.bin", "climbs out"},
      {"%2e%2e/secret.bin", "climbs out"},
      {"..%2Fsecret.bin", "climbs out"},
      {"sub/../../secret.bin", "climbs out"},
      {"file://" + secret.string(), "scheme"},
      {"http://example.com/x.bin", "scheme"},
      {"..\\\\secret.bin", "backslash"},
  };
  for (const auto& [uri, why] : cases) {
    write_bytes(dir / "model" / "m.gltf", head + uri + tail);
    const pid_t pid = fork();  // a reader that opens the FIFO blocks: let it block in a child
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        gg::read_gltf(dir / "model" / "m.gltf");
        _exit(1);
      } catch (const gg::InvalidInputError& e) {
        const std::string m = e.what();
        _exit(m.find("m.gltf: buffer 0 refers to") != std::string::npos && m.find(why) != std::string::npos ? 0 : 2);
      } catch (...) {
        _exit(3);
      }
    }
    int status = -1;
    for (int i = 0; i < 1000 && waitpid(pid, &status, WNOHANG) == 0; ++i) usleep(10000);
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ADD_FAILURE() << uri << ": the reader opened the file (it blocked on the FIFO)";
      continue;
    }
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << uri << ": 1 accepted, 2 wrong message, 3 wrong type (status " << status << ")";
  }
  // An image URI is checked the same way.
  write_bytes(dir / "model" / "i.gltf", R"({"asset": {"version": "2.0"}, "images": [{"uri": "../x.png"}]})");
  GG_EXPECT_THROW_MSG(gg::read_gltf(dir / "model" / "i.gltf"), gg::InvalidInputError, "image 0 refers to '../x.png'");
}

// A symbolic link inside the folder that points outside is not followed either.
TEST(Gltf, DoesNotFollowASymlinkOutOfItsFolder) {
  TempDir dir;
  fs::create_directories(dir / "model");
  write_bytes(dir / "outside.bin", std::string(36, '\0'));
  fs::create_symlink(dir / "outside.bin", dir / "model" / "link.bin");
  write_bytes(dir / "model" / "m.gltf", R"({"asset": {"version": "2.0"},
    "buffers": [{"uri": "link.bin", "byteLength": 36}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]})");
  GG_EXPECT_THROW_MSG(gg::read_gltf(dir / "model" / "m.gltf"), gg::InvalidInputError, "m.gltf");
  // The same buffer as a real file inside the folder is read.
  fs::remove(dir / "model" / "link.bin");
  std::string tri(36, '\0');
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::memcpy(tri.data(), xyz, sizeof xyz);
  write_bytes(dir / "model" / "link.bin", tri);
  EXPECT_EQ(gg::read_gltf(dir / "model" / "m.gltf").V.rows(), 3);
}
