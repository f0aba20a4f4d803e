// Metres, placement, normals and named openings of the exported garment; the files of every format.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include <Eigen/Geometry>
#include <unistd.h>

#include "gg/core/errors.h"
#include "gg/io/gltf.h"
#include "gg/io/obj.h"
#include "gg/io/usda.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "gg/pipeline/export_garment.h"
#include "gg/pipeline/garment_files.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_export_" + name);
}

gg::MatX3d random_points(int n, double scale) {
  gg::MatX3d V = gg::MatX3d::Random(n, 3) * scale;
  return V;
}

}  // namespace

TEST(MetricPlacement, ImageCameraMapsThePlacedResultExactly) {
  const gg::MatX3d templ = random_points(50, 35.0);   // a template in centimetres (70 cm box)
  const gg::MatX3d guide = random_points(40, 1.0);    // the guide's frame: longest side ~2
  gg::MatX3d result = random_points(60, 0.9);
  result.col(1).array() += 0.3;
  const gg::UnitChoice cm = gg::choose_unit("", (templ.colwise().maxCoeff() - templ.colwise().minCoeff()).maxCoeff(), "--template-units");
  EXPECT_EQ(cm.unit, gg::LengthUnit::kCentimetre);
  const gg::MetricPlacement p = gg::metric_placement(templ, cm, guide, result, {});
  // The template's longest side (in metres) over the guide's.
  const double t = (templ.colwise().maxCoeff() - templ.colwise().minCoeff()).maxCoeff() * 0.01;
  const double g = (guide.colwise().maxCoeff() - guide.colwise().minCoeff()).maxCoeff();
  EXPECT_NEAR(p.scale, t / g, 1e-12);
  const gg::MatX3d M = gg::apply_placement(p, result);
  // Origin at the bottom centre.
  EXPECT_NEAR(M.col(1).minCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(M.col(0).minCoeff() + M.col(0).maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(M.col(2).minCoeff() + M.col(2).maxCoeff(), 0.0, 1e-12);
  const gg::PixelFromXy A = gg::make_pixel_from_xy(123.0, 400.0, 300.0);
  const gg::PixelFromXy B = gg::placed_pixel_from_xy(A, p);
  for (int i = 0; i < result.rows(); ++i) {
    const Eigen::Vector2d before = A * Eigen::Vector3d(result(i, 0), result(i, 1), 1.0);
    const Eigen::Vector2d after = B * Eigen::Vector3d(M(i, 0), M(i, 1), 1.0);
    EXPECT_LT((before - after).norm(), 1e-9);
  }
  EXPECT_NO_THROW(gg::image_camera(B, 800, 600));  // still a similarity the renderer accepts
}

TEST(MetricPlacement, HeightOrWidthOverrideAndUnitsGiven) {
  const gg::MatX3d templ = random_points(30, 0.35);
  const gg::MatX3d guide = random_points(30, 1.0);
  const gg::MatX3d result = random_points(30, 1.0);
  gg::MetricOptions o;
  o.garment_height_m = 0.8;
  const gg::MetricPlacement h = gg::metric_placement(templ, {}, guide, result, o);
  const gg::MatX3d Mh = gg::apply_placement(h, result);
  EXPECT_NEAR(Mh.col(1).maxCoeff() - Mh.col(1).minCoeff(), 0.8, 1e-12);
  o = {};
  o.garment_width_m = 0.55;
  const gg::MatX3d Mw = gg::apply_placement(gg::metric_placement(templ, {}, guide, result, o), result);
  EXPECT_NEAR(Mw.col(0).maxCoeff() - Mw.col(0).minCoeff(), 0.55, 1e-12);
  // The same template given in millimetres is 1000x smaller in metres than read as metres.
  const gg::UnitChoice mm = gg::choose_unit("mm", 0.7, "--template-units");
  const gg::UnitChoice m = gg::choose_unit("m", 0.7, "--template-units");
  EXPECT_NEAR(gg::metric_placement(templ, m, guide, result, {}).scale /
                  gg::metric_placement(templ, mm, guide, result, {}).scale, 1000.0, 1e-9);
  EXPECT_THROW(gg::choose_unit("furlong", 0.7, "--template-units"), gg::InvalidInputError);
}

TEST(ExportMesh, NormalsAreSmoothOutwardAndEqualAcrossSeams) {
  const gg::TriMesh shirt = gg::make_tshirt_mesh({.edge_length = 0.05});
  // Split every position once more at a fake seam: duplicate the vertices of face 0.
  gg::TriMesh split = shirt;
  const int n = split.num_vertices();
  split.V.conservativeResize(n + 3, 3);
  for (int k = 0; k < 3; ++k) {
    split.V.row(n + k) = shirt.V.row(shirt.F(0, k));
    split.F(0, k) = n + k;
  }
  const gg::ExportMesh e = gg::prepare_export_mesh(split);
  ASSERT_TRUE(e.mesh.has_normals());
  EXPECT_EQ(e.welded_vertices, n);
  for (int k = 0; k < 3; ++k) {
    // Both copies of a split position get one normal.
    EXPECT_EQ(e.welded_index(n + k), e.welded_index(shirt.F(0, k)));
    EXPECT_EQ(e.mesh.FN(0, k), e.welded_index(shirt.F(0, k)));
  }
  for (Eigen::Index i = 0; i < e.mesh.N.rows(); ++i) EXPECT_NEAR(e.mesh.N.row(i).norm(), 1.0, 1e-9);
  // Smooth and outward: at each corner the vertex normal agrees with the face normal.
  int disagree = 0;
  for (Eigen::Index f = 0; f < e.mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = e.mesh.V.row(e.mesh.F(f, 0)), b = e.mesh.V.row(e.mesh.F(f, 1)),
                          c = e.mesh.V.row(e.mesh.F(f, 2));
    const Eigen::Vector3d fn = (b - a).cross(c - a).normalized();
    for (int k = 0; k < 3; ++k)
      if (fn.dot(e.mesh.N.row(e.mesh.FN(f, k))) < 0.5) ++disagree;
  }
  EXPECT_LT(disagree, e.mesh.F.rows() * 3 / 50);  // only at creases (shoulders, sleeve rims)
}

TEST(ExportMesh, OpeningsOfATShirtAreNamedByPlace) {
  const gg::ExportMesh e = gg::prepare_export_mesh(gg::make_tshirt_mesh({.edge_length = 0.05}));
  const nlohmann::json o = gg::named_openings(e);
  ASSERT_EQ(o.size(), 4u);
  std::set<std::string> names;
  for (const auto& x : o) {
    names.insert(x["name"].get<std::string>());
    EXPECT_GT(x["vertices"].size(), 3u);
    EXPECT_GT(x["area"].get<double>(), 0.0);
  }
  // Neck at the top centre, hem at the bottom, sleeves to both sides.
  EXPECT_TRUE(names.count("top")) << o.dump();
  EXPECT_TRUE(names.count("bottom")) << o.dump();
  int sides = 0;
  for (const auto& s : names) sides += (s.find("_left") != std::string::npos) + (s.find("_right") != std::string::npos);
  EXPECT_EQ(sides, 2) << o.dump();
}

TEST(GarmentFiles, EveryFormatCarriesNormalsAndTheGlbWeldsBack) {
  const fs::path d = temp_dir("formats");
  gg::ExportMesh e = gg::prepare_export_mesh(gg::make_tshirt_mesh({.edge_length = 0.06}));
  gg::GarmentFiles files;
  files.formats = gg::parse_mesh_formats("OBJ, glb,usd,ply,obj");
  EXPECT_EQ(files.formats, (std::vector<std::string>{"obj", "glb", "usda", "ply"}));
  files.texture = cv::Mat(32, 32, CV_8UC3, cv::Scalar(10, 200, 30));
  const auto written = gg::write_garment_files(d, "garment", e, files);
  for (const char* f : {"garment.obj", "garment.mtl", "garment.glb", "garment.usda", "garment.ply", "texture.png"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
    EXPECT_NE(std::find(written.begin(), written.end(), f), written.end()) << f;
  }
  const gg::TriMesh obj = gg::read_obj(d / "garment.obj");
  ASSERT_TRUE(obj.has_normals());  // every face references a vn
  EXPECT_EQ(obj.F, e.mesh.F);
  const gg::TriMesh glb = gg::read_gltf(d / "garment.glb");
  EXPECT_EQ(glb.F, e.mesh.F);  // welded back exactly by _GARMENT_VERTEX
  EXPECT_LT((glb.V - e.mesh.V).cwiseAbs().maxCoeff(), 1e-6);
  ASSERT_TRUE(glb.has_normals());
  gg::UsdaInfo info;
  const gg::TriMesh usd = gg::read_usda(d / "garment.usda", &info);
  EXPECT_EQ(usd.F, e.mesh.F);
  EXPECT_EQ(info.meters_per_unit, 1.0);
  EXPECT_EQ(info.up_axis, "Y");
  EXPECT_EQ(info.texture, "texture.png");
  EXPECT_EQ(info.surface_shader, "UsdPreviewSurface");
  EXPECT_THROW(gg::parse_mesh_formats("obj,stl"), gg::InvalidInputError);
  fs::remove_all(d);
}
