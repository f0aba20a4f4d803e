// USD text files: written directly and parsed back (points, faces, normals, UVs, material, stage
// metadata), and bad files refused with the file's name.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/usda.h"
#include "gg/mesh/primitives.h"
#include "io/io_test_util.h"

using gg::test::TempDir;

TEST(Usda, RoundTripKeepsMeshUvsNormalsAndMetadata) {
  TempDir dir;
  gg::TriMesh m = gg::make_sphere(0.4, 12, 8);
  ASSERT_TRUE(m.has_uvs());
  m.N = m.V.rowwise().normalized();
  m.FN = m.F;
  gg::UsdaWriteOptions o;
  o.meters_per_unit = 0.01;
  o.texture_path = "tex/t.png";
  gg::write_usda(m, dir / "s.usda", o);
  gg::UsdaInfo info;
  const gg::TriMesh r = gg::read_usda(dir / "s.usda", &info);
  EXPECT_EQ(r.F, m.F);
  EXPECT_LT((r.V - m.V).cwiseAbs().maxCoeff(), 1e-6);
  ASSERT_TRUE(r.has_uvs());
  ASSERT_TRUE(r.has_normals());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT((r.UV.row(r.FUV(f, k)) - m.UV.row(m.FUV(f, k))).norm(), 1e-6);
      EXPECT_LT((r.N.row(r.FN(f, k)) - m.N.row(m.FN(f, k))).norm(), 1e-6);
    }
  EXPECT_DOUBLE_EQ(info.meters_per_unit, 0.01);
  EXPECT_EQ(info.up_axis, "Y");
  EXPECT_EQ(info.texture, "tex/t.png");
  EXPECT_EQ(info.surface_shader, "UsdPreviewSurface");
  const std::string text = gg::read_text_file(dir / "s.usda");
  EXPECT_EQ(text.rfind("#usda 1.0", 0), 0u);
  EXPECT_NE(text.find("interpolation = \"vertex\""), std::string::npos);
  EXPECT_NE(text.find("UsdUVTexture"), std::string::npos);
}

TEST(Usda, NormalsSplitPerCornerAreFaceVarying) {
  TempDir dir;
  gg::TriMesh m = gg::make_sphere(1.0, 8, 6);
  // Flat shading: one normal per face corner.
  m.N.resize(m.F.rows(), 3);
  m.FN.resize(m.F.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    m.N.row(f) = (b - a).cross(c - a).normalized();
    m.FN.row(f).setConstant(int(f));
  }
  gg::write_usda(m, dir / "f.usda");
  const gg::TriMesh r = gg::read_usda(dir / "f.usda");
  EXPECT_NE(gg::read_text_file(dir / "f.usda").find("interpolation = \"faceVarying\""), std::string::npos);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_LT((r.N.row(r.FN(f, k)) - m.N.row(f)).norm(), 1e-6);
}

TEST(Usda, BadFilesNameTheFile) {
  TempDir dir;
  gg::write_text_file(dir / "x.usda", "not usd\n");
  GG_EXPECT_THROW_MSG(gg::read_usda(dir / "x.usda"), gg::InvalidInputError, "x.usda");
  gg::write_text_file(dir / "y.usda", "#usda 1.0\ndef Xform \"a\" {}\n");
  GG_EXPECT_THROW_MSG(gg::read_usda(dir / "y.usda"), gg::InvalidInputError, "no Mesh");
  GG_EXPECT_THROW_MSG(gg::read_usda(dir / "none.usda"), gg::IoError, "none.usda");
}
