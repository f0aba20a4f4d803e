#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include <Eigen/Geometry>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/obj.h"
#include "gg/mesh/primitives.h"
#include "io/io_test_util.h"

namespace fs = std::filesystem;
using gg::test::TempDir;
using gg::test::same;
using gg::test::write_bytes;

namespace {

// A sphere whose vertices, UVs, normals and faces are shuffled and whose coordinates use all 17
// significant digits, so that any reordering or rounding in the writer or reader shows.
gg::TriMesh scrambled_mesh() {
  gg::TriMesh m = gg::make_sphere(1.0, 10, 7);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  auto permute_rows = [&](auto& X, auto& FX) {
    std::vector<int> p(static_cast<size_t>(X.rows()));
    std::iota(p.begin(), p.end(), 0);
    std::shuffle(p.begin(), p.end(), rng);
    auto Y = X;
    for (Eigen::Index i = 0; i < X.rows(); ++i) Y.row(p[i]) = X.row(i);
    X = Y;
    for (Eigen::Index f = 0; f < FX.rows(); ++f)
      for (int k = 0; k < 3; ++k) FX(f, k) = p[FX(f, k)];
  };
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int d = 0; d < 3; ++d) m.V(i, d) += jitter(rng);
  for (Eigen::Index i = 0; i < m.UV.rows(); ++i)
    for (int d = 0; d < 2; ++d) m.UV(i, d) += jitter(rng);
  permute_rows(m.V, m.F);
  permute_rows(m.UV, m.FUV);
  // Per-face normals with their own index buffer (a different count from V and UV).
  m.N.resize(m.F.rows(), 3);
  m.FN.resize(m.F.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::RowVector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    m.N.row(f) = (b - a).cross(c - a).normalized();
    m.FN.row(f).setConstant(static_cast<int>(f));
  }
  permute_rows(m.N, m.FN);
  // Shuffle the faces too (rotating each face's corners keeps the orientation).
  std::vector<int> p(static_cast<size_t>(m.F.rows()));
  std::iota(p.begin(), p.end(), 0);
  std::shuffle(p.begin(), p.end(), rng);
  gg::MatX3i F = m.F, FUV = m.FUV, FN = m.FN;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const int r = static_cast<int>(f % 3);
    for (int k = 0; k < 3; ++k) {
      F(p[f], k) = m.F(f, (k + r) % 3);
      FUV(p[f], k) = m.FUV(f, (k + r) % 3);
      FN(p[f], k) = m.FN(f, (k + r) % 3);
    }
  }
  m.F = F;
  m.FUV = FUV;
  m.FN = FN;
  m.group_names = {"front", "back"};
  m.face_group.resize(m.F.rows());
  m.material_names = {"cloth", "trim"};
  m.face_material.resize(m.F.rows());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    m.face_group(f) = f < m.F.rows() / 2 ? 0 : 1;
    m.face_material(f) = (f / 7) % 2;
  }
  return m;
}

}  // namespace

TEST(Obj, RoundTripPreservesExactOrderAndValues) {
  TempDir dir;
  const gg::TriMesh m = scrambled_mesh();
  ASSERT_NE(m.UV.rows(), m.V.rows());  // UV seams: separate index buffer is exercised
  gg::write_obj(m, dir / "a.obj");
  const gg::TriMesh r = gg::read_obj(dir / "a.obj");
  EXPECT_TRUE(same(r.V, m.V));
  EXPECT_TRUE(same(r.UV, m.UV));
  EXPECT_TRUE(same(r.N, m.N));
  EXPECT_TRUE(same(r.F, m.F));
  EXPECT_TRUE(same(r.FUV, m.FUV));
  EXPECT_TRUE(same(r.FN, m.FN));
  EXPECT_EQ(r.group_names, m.group_names);
  EXPECT_TRUE(same(r.face_group, m.face_group));
  EXPECT_EQ(r.material_names, m.material_names);
  EXPECT_TRUE(same(r.face_material, m.face_material));
  EXPECT_TRUE(fs::exists(dir / "a.mtl"));
  // Atomic writes leave no temporaries behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) (void)e, ++files;
  EXPECT_EQ(files, 2);
}

TEST(Obj, WritesWithoutUvsOrNormals) {
  TempDir dir;
  gg::TriMesh m = gg::make_icosphere(1.0, 1);
  m.UV.resize(0, 2);
  m.FUV.resize(0, 3);
  gg::write_obj(m, dir / "plain.obj");
  const gg::TriMesh r = gg::read_obj(dir / "plain.obj");
  EXPECT_TRUE(same(r.V, m.V));
  EXPECT_TRUE(same(r.F, m.F));
  EXPECT_EQ(r.UV.rows(), 0);
  EXPECT_EQ(r.N.rows(), 0);
  EXPECT_FALSE(fs::exists(dir / "plain.mtl"));
}

constexpr const char* kHandWritten = R"(# quads, negative indices, groups, a missing .mtl
mtllib missing.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
g front
usemtl cloth
f -4/-4 -3/-3 -2/-2 -1/-1
v 2 0 0
v 2 1 0
o back
usemtl lining
f 2/2 5/2 6/3 3/3
  f 1/1 2/2 3/3 4/4 3/3
)";

TEST(Obj, HandWrittenQuadsNegativeIndicesGroupsMissingMtl) {
  TempDir dir;
  write_bytes(dir / "h.obj", kHandWritten);
  const gg::TriMesh m = gg::read_obj(dir / "h.obj");  // the missing .mtl is only a warning
  ASSERT_EQ(m.num_vertices(), 6);
  gg::MatX3i F(7, 3), FUV(7, 3);
  F << 0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2, 0, 1, 2, 0, 2, 3, 0, 3, 2;  // fans in file order
  FUV << 0, 1, 2, 0, 2, 3, 1, 1, 2, 1, 2, 2, 0, 1, 2, 0, 2, 3, 0, 3, 2;
  EXPECT_TRUE(same(m.F, F)) << m.F;
  EXPECT_TRUE(same(m.FUV, FUV)) << m.FUV;
  EXPECT_EQ(m.V(4, 0), 2.0);
  EXPECT_EQ(m.UV(2, 0), 1.0);
  EXPECT_EQ(m.UV(2, 1), 1.0);
  EXPECT_EQ(m.group_names, (std::vector<std::string>{"front", "back"}));
  EXPECT_EQ(m.material_names, (std::vector<std::string>{"cloth", "lining"}));
  Eigen::VectorXi g(7), mat(7);
  g << 0, 0, 1, 1, 1, 1, 1;
  mat << 0, 0, 1, 1, 1, 1, 1;
  EXPECT_TRUE(same(m.face_group, g));
  EXPECT_TRUE(same(m.face_material, mat));
  EXPECT_TRUE(m.texture_path.empty());

  // read - write - read gives the same mesh again.
  gg::write_obj(m, dir / "h2.obj");
  const gg::TriMesh r = gg::read_obj(dir / "h2.obj");
  EXPECT_TRUE(same(r.V, m.V));
  EXPECT_TRUE(same(r.UV, m.UV));
  EXPECT_TRUE(same(r.F, m.F));
  EXPECT_TRUE(same(r.FUV, m.FUV));
  EXPECT_EQ(r.group_names, m.group_names);
  EXPECT_TRUE(same(r.face_group, m.face_group));
  EXPECT_EQ(r.material_names, m.material_names);
  EXPECT_TRUE(same(r.face_material, m.face_material));
}

TEST(Obj, TexturePathFromMtlAndWrittenRelative) {
  TempDir dir;
  fs::create_directories(dir / "in/tex");
  fs::create_directories(dir / "out");
  write_bytes(dir / "in/tex/skin.png", "not read by the OBJ reader");
  write_bytes(dir / "in/m.mtl", "newmtl cloth\nKd 1 1 1\nmap_Kd tex/skin.png\n");
  write_bytes(dir / "in/m.obj",
              "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
              "usemtl cloth\nf 1/1 2/2 3/3\n");
  const gg::TriMesh m = gg::read_obj(dir / "in/m.obj");
  EXPECT_EQ(fs::absolute(m.texture_path).lexically_normal(),
            fs::absolute(dir / "in/tex/skin.png").lexically_normal());

  gg::write_obj(m, dir / "out/copy.obj");
  const std::string mtl = gg::read_text_file(dir / "out/copy.mtl");
  EXPECT_NE(mtl.find("map_Kd ../in/tex/skin.png"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("newmtl cloth"), std::string::npos) << mtl;
  const gg::TriMesh r = gg::read_obj(dir / "out/copy.obj");
  EXPECT_EQ(fs::absolute(r.texture_path).lexically_normal(),
            fs::absolute(dir / "in/tex/skin.png").lexically_normal());

  // A texture named in the options overrides the mesh's and gets a default material.
  gg::TriMesh plain = m;
  plain.material_names.clear();
  plain.face_material.resize(0);
  gg::ObjWriteOptions opt;
  opt.texture_path = dir / "out/other.png";
  gg::write_obj(plain, dir / "out/p.obj", opt);
  EXPECT_NE(gg::read_text_file(dir / "out/p.mtl").find("map_Kd other.png"), std::string::npos);
  EXPECT_EQ(fs::absolute(gg::read_obj(dir / "out/p.obj").texture_path).lexically_normal(),
            fs::absolute(dir / "out/other.png").lexically_normal());
}

TEST(Obj, MissingFileIsIoErrorNamingIt) {
  TempDir dir;
  const fs::path p = dir / "nothing_here.obj";
  GG_EXPECT_THROW_MSG(gg::read_obj(p), gg::IoError, p.string());
}

TEST(Obj, BinaryGarbageIsRejected) {
  TempDir dir;
  std::string bytes;
  std::mt19937 rng(3);
  for (int i = 0; i < 4096; ++i) bytes.push_back(static_cast<char>(rng() & 0xff));
  write_bytes(dir / "garbage.obj", bytes);
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "garbage.obj"), gg::InvalidInputError, "garbage.obj: not an OBJ");
  // Text with an embedded NUL byte (tinyobjloader would silently stop the line there).
  write_bytes(dir / "nul.obj", std::string("v 0 0 0\nv 1 0\0 0\nv 0 1 0\nf 1 2 3\n", 32));
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "nul.obj"), gg::InvalidInputError, "nul.obj");
}

TEST(Obj, OutOfRangeIndicesAreCountedAndNamed) {
  TempDir dir;
  write_bytes(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 2 40\nf 40 3 2\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "range.obj"), gg::InvalidInputError,
                      "range.obj: 2 faces reference vertex 40, but the file has 4 vertices");
  write_bytes(dir / "neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "neg.obj"), gg::InvalidInputError,
                      "neg.obj: 1 face references vertex -9, but the file has 3 vertices");
  write_bytes(dir / "uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/2\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "uv.obj"), gg::InvalidInputError,
                      "uv.obj: 1 face references texture coordinate 2, but the file has 1");
  write_bytes(dir / "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "zero.obj"), gg::InvalidInputError, "zero.obj");
}

TEST(Obj, NanInfAndBadNumbersAreRejected) {
  TempDir dir;
  write_bytes(dir / "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "nan.obj"), gg::InvalidInputError, "nan.obj: line 2");
  write_bytes(dir / "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "inf.obj"), gg::InvalidInputError, "inf.obj: line 3");
  write_bytes(dir / "word.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "word.obj"), gg::InvalidInputError,
                      "word.obj: line 2: 'zero' is not a number");
  write_bytes(dir / "uvnan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 -inf\nf 1/1 2/1 3/1\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "uvnan.obj"), gg::InvalidInputError, "uvnan.obj: line 4");
}

TEST(Obj, EmptyMeshIsRejected) {
  TempDir dir;
  write_bytes(dir / "empty.obj", "");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "empty.obj"), gg::InvalidInputError, "empty.obj");
  write_bytes(dir / "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  GG_EXPECT_THROW_MSG(gg::read_obj(dir / "points.obj"), gg::InvalidInputError,
                      "points.obj: the mesh has no faces");
}

TEST(Obj, FromMemoryMatchesFile) {
  const gg::TriMesh m = gg::read_obj_from_memory(
      "v 0 0 0\r\nv 1 0 0\rv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", "mem");
  EXPECT_EQ(m.num_vertices(), 4);  // \r\n, lone \r and \n all end lines
  EXPECT_EQ(m.num_faces(), 2);
}

// tinyobjloader wraps face indices that do not fit in int ("4294967299" would become 3).
TEST(Obj, RefusesFaceIndicesThatOverflow) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  for (const std::string f : {"f 1 2 4294967299\n", "f 1/1 2/1 -4294967297/1\n", "f 1 2 99999999999999999999999\n",
                              "f 1//2147483648 2//1 3//1\n"}) {
    GG_EXPECT_THROW_MSG(gg::read_obj_from_memory(v + "vt 0 0\nvn 0 0 1\n" + f, "big.obj"), gg::InvalidInputError,
                        "big.obj: line 7: index");
  }
  // The largest index that fits is not an overflow (it is out of range for this file, though).
  GG_EXPECT_THROW_MSG(gg::read_obj_from_memory(v + "f 1 2 2147483647\n", "max.obj"), gg::InvalidInputError, "max.obj");
  EXPECT_EQ(gg::read_obj_from_memory(v + "f 1 2 3\nf -1 -2 -3\n", "ok.obj").F.rows(), 2);
}
