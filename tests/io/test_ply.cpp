#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/ply.h"
#include "gg/mesh/primitives.h"
#include "io/io_test_util.h"

namespace fs = std::filesystem;
using gg::test::TempDir;
using gg::test::same;
using gg::test::write_bytes;

namespace {

// Appends a value in the requested byte order.
template <typename T>
void put(std::string& s, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big != (std::endian::native == std::endian::big))
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  s.append(b, sizeof(T));
}

constexpr const char* kAscii = R"(ply
format ascii 1.0
comment a quad and a triangle
element vertex 5
property float x
property float y
property float z
property float nx
property float ny
property float nz
property float s
property float t
element face 2
property list uchar int vertex_indices
end_header
0 0 0 0 0 1 0 0
1 0 0 0 0 1 1 0
1 1 0 0 0 1 1 1
0 1 0 0 0 1 0 1
2 0.5 0 0 0 1 0.25 0.75
4 0 1 2 3
3 1 4 2
)";

std::string binary_ply(bool big) {
  std::string s = std::string("ply\nformat ") +
                  (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
                  "property double z\nproperty uchar red\nelement face 1\n"
                  "property list uint ushort vertex_indices\nproperty int flags\n"
                  "element edge 1\nproperty list uchar int vertex_index\nend_header\n";
  const double V[4][3] = {{0, 0, 0}, {1.25, 0, 0}, {1, 1, -3.5}, {0, 1, 1e-7}};
  for (const auto& v : V) {
    for (double x : v) put(s, x, big);
    put<uint8_t>(s, 200, big);
  }
  put<uint32_t>(s, 4, big);
  for (uint16_t i : {0, 1, 2, 3}) put(s, i, big);
  put<int32_t>(s, -1, big);
  put<uint8_t>(s, 2, big);  // edge list, read and dropped
  put<int32_t>(s, 0, big);
  put<int32_t>(s, 1, big);
  return s;
}

}  // namespace

TEST(Ply, ReadsAscii) {
  TempDir dir;
  write_bytes(dir / "a.ply", kAscii);
  const gg::TriMesh m = gg::read_ply(dir / "a.ply");
  ASSERT_EQ(m.num_vertices(), 5);
  gg::MatX3i F(3, 3);
  F << 0, 1, 2, 0, 2, 3, 1, 4, 2;
  EXPECT_TRUE(same(m.F, F)) << m.F;
  EXPECT_TRUE(same(m.FUV, F));
  EXPECT_TRUE(same(m.FN, F));
  EXPECT_EQ(m.V(4, 0), 2.0);
  EXPECT_EQ(m.V(4, 1), 0.5);
  EXPECT_EQ(m.UV(4, 0), 0.25);
  EXPECT_EQ(m.UV(4, 1), 0.75);
  EXPECT_EQ(m.N(2, 2), 1.0);
}

TEST(Ply, ReadsBinaryBothByteOrders) {
  TempDir dir;
  for (bool big : {false, true}) {
    const fs::path p = dir / (big ? "be.ply" : "le.ply");
    write_bytes(p, binary_ply(big));
    const gg::TriMesh m = gg::read_ply(p);
    ASSERT_EQ(m.num_vertices(), 4) << p;
    gg::MatX3d V(4, 3);
    V << 0, 0, 0, 1.25, 0, 0, 1, 1, -3.5, 0, 1, 1e-7;
    EXPECT_TRUE(same(m.V, V)) << m.V;
    gg::MatX3i F(2, 3);
    F << 0, 1, 2, 0, 2, 3;
    EXPECT_TRUE(same(m.F, F)) << m.F;
    EXPECT_FALSE(m.has_uvs());
  }
}

TEST(Ply, WriteReadRoundTrip) {
  TempDir dir;
  const gg::TriMesh grid = gg::make_grid(2.0, 1.0, 7, 5);
  gg::write_ply(grid, dir / "grid.ply");
  const gg::TriMesh r = gg::read_ply(dir / "grid.ply");
  EXPECT_TRUE(same(r.V, grid.V));
  EXPECT_TRUE(same(r.F, grid.F));
  ASSERT_TRUE(r.has_uvs());  // the grid has one UV per vertex
  for (Eigen::Index f = 0; f < grid.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(r.UV.row(r.FUV(f, k)), grid.UV.row(grid.FUV(f, k)));

  // A mesh with UV seams keeps its positions and faces but gets no per-vertex UVs.
  const gg::TriMesh sphere = gg::make_sphere(1.0, 9, 6);
  gg::write_ply(sphere, dir / "sphere.ply");
  const gg::TriMesh s = gg::read_ply(dir / "sphere.ply");
  EXPECT_TRUE(same(s.V, sphere.V));
  EXPECT_TRUE(same(s.F, sphere.F));
  EXPECT_FALSE(s.has_uvs());
}

TEST(Ply, TruncatedBinaryIsRejected) {
  TempDir dir;
  gg::write_ply(gg::make_icosphere(1.0, 2), dir / "full.ply");
  const std::string full = gg::read_text_file(dir / "full.ply");
  for (size_t cut : {size_t{5}, size_t{13}, full.size() / 2}) {
    write_bytes(dir / "cut.ply", full.substr(0, full.size() - cut));
    GG_EXPECT_THROW_MSG(gg::read_ply(dir / "cut.ply"), gg::InvalidInputError, "cut.ply: the file is truncated");
  }
}

TEST(Ply, HugeCountsAreRejectedWithoutAllocating) {
  TempDir dir;
  write_bytes(dir / "count.ply",
              "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\n"
              "property float y\nproperty float z\nend_header\n\x01\x02");
  GG_EXPECT_THROW_MSG(gg::read_ply(dir / "count.ply"), gg::InvalidInputError, "count.ply: the file is truncated");
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put<float>(s, static_cast<float>(i), false);
  put<uint32_t>(s, 0xfffffff0u, false);  // a list claiming four billion entries
  put<int32_t>(s, 0, false);
  write_bytes(dir / "list.ply", s);
  GG_EXPECT_THROW_MSG(gg::read_ply(dir / "list.ply"), gg::InvalidInputError, "list.ply: the file is truncated");
  write_bytes(dir / "big.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n");
  GG_EXPECT_THROW_MSG(gg::read_ply(dir / "big.ply"), gg::InvalidInputError, "big.ply: bad PLY header");
}

TEST(Ply, OutOfRangeIndicesAreNamed) {
  TempDir dir;
  write_bytes(dir / "range.ply",
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n");
  GG_EXPECT_THROW_MSG(gg::read_ply(dir / "range.ply"), gg::InvalidInputError,
                      "range.ply: 1 faces reference vertex 7, but the file has 3 vertices");
}

TEST(Ply, BadHeadersAndNumbersAreRejected) {
  TempDir dir;
  const std::pair<const char*, const char*> cases[] = {
      {"noply.ply", "solid x\nendsolid\n"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"},
      {"format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"},
      {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n"},
      {"noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float q\nend_header\n1\n"},
      {"word.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"},
      {"nan.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"},
      {"noface.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"},
      {"empty.ply", ""},
  };
  for (const auto& [name, text] : cases) {
    write_bytes(dir / name, text);
    GG_EXPECT_THROW_MSG(gg::read_ply(dir / name), gg::InvalidInputError, name);
  }
  GG_EXPECT_THROW_MSG(gg::read_ply(dir / "missing.ply"), gg::IoError, "missing.ply");
}
