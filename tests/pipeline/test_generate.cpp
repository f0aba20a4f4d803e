// End to end: a garment picture drawn by code -> generate -> a garment that covers the picture's
// garment when placed with pixel_from_xy, with the template's openings and layout.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstdlib>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/eval/silhouette.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"
#include "gg/pipeline/example_image.h"
#include "gg/pipeline/generate.h"
#include "gg/pipeline/template_library.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = gg::test::unique_temp_path("gg_generate_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

cv::Mat drawn_mask(const cv::Mat& photo) {
  // The example photo's background is (246, 246, 246); the white print is inside the garment.
  cv::Mat gray, mask;
  cv::cvtColor(photo, gray, cv::COLOR_BGR2GRAY);
  mask = gray < 240;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  mask.setTo(0);
  cv::drawContours(mask, contours, -1, cv::Scalar(255), cv::FILLED);
  return mask;
}

}  // namespace

TEST(Generate, PhotoToGarmentInTheImageFrame) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const fs::path d = temp_dir("photo");
  const cv::Mat photo = gg::make_example_photo("tshirt", 400);
  gg::write_png(photo, d / "photo.png");
  gg::GenerateOptions o;
  o.image = d / "photo.png";
  o.template_spec = "tshirt";
  o.out = d / "out";
  o.deform.iterations = 150;
  o.deform.cd_decay_start = 100;
  o.deform.mesh_samples = o.deform.guide_samples = 3000;
  o.deform.views = 2;
  o.deform.view_size = 128;
  o.silhouette_side = 160;
  o.texture_size = 256;
  const nlohmann::json report = gg::generate_garment(o);
  for (const char* f : {"garment.obj", "garment.glb", "mask.png", "guide.obj", "report.json",
                        "report.html", "loss.svg", "renders/before_after.png", "texture.png",
                        "garment.mtl", "renders/textured.png"}) {
    EXPECT_TRUE(fs::exists(o.out / f)) << f;
  }
  // Nothing but the output directory is left beside it.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(d)) (void)e, ++entries;
  EXPECT_EQ(entries, 2);

  const gg::TriMesh templ = gg::builtin_template("tshirt");
  const gg::TriMesh result = gg::read_mesh(o.out / "garment.obj");
  ASSERT_EQ(result.num_vertices(), templ.num_vertices());
  ASSERT_EQ(result.F, templ.F);
  ASSERT_EQ(result.FUV, templ.FUV);

  Eigen::Matrix<double, 2, 3> A;
  const auto& m = report["image_camera"]["pixel_from_xy"];
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) A(r, c) = m[r][c].get<double>();
  const cv::Mat placed = gg::silhouette_in_image(result.V, result.F, A, photo.cols, photo.rows);
  const double iou = gg::mask_iou(placed, drawn_mask(photo));
  EXPECT_GT(iou, 0.8) << "front IoU of the placed result with the drawn garment";
  EXPECT_EQ(gg::boundary_loops(result.V, result.F).size(), 4u);
  EXPECT_GT(gg::analyze_quality(result.V, result.F).min_angle.p01, 15.0);
  EXPECT_TRUE(report.contains("texture"));
  EXPECT_NEAR(report["fit"]["silhouette_iou"].get<double>(), iou, 0.05);
  EXPECT_LT(report["fit"]["texture_mae"].get<double>(), 0.15);
  EXPECT_EQ(result.texture_path.filename(), "texture.png");

  // Per-stage wall times: every stage, none negative, together no more than the deformation's
  // own total plus the rest (the deformation stage includes deform_to_guide's total).
  const auto& st = report["stage_timings_s"];
  for (const char* s : {"segmentation", "template", "guide", "deformation", "texture", "placement",
                        "fit_measures", "export"}) {
    ASSERT_TRUE(st.contains(s)) << s;
    EXPECT_GE(st[s].get<double>(), 0.0) << s;
  }
  EXPECT_GE(st["deformation"].get<double>(), report["timings_s"]["total"].get<double>());
  EXPECT_GT(st["export"].get<double>(), 0.0);
  // The convergence stop is on for generate: the report says whether it converged.
  EXPECT_TRUE(report.contains("converged"));
  EXPECT_TRUE(report["convergence_phases"].is_array());

  // Metres and the placement: the 0.7 m built-in T-shirt stays T-shirt sized, standing on y = 0
  // with its vertical axis at x = z = 0.
  const Eigen::RowVector3d lo = result.V.colwise().minCoeff(), hi = result.V.colwise().maxCoeff();
  EXPECT_GT(hi.y() - lo.y(), 0.45);
  EXPECT_LT(hi.y() - lo.y(), 1.0);
  EXPECT_NEAR(lo.y(), 0.0, 1e-6);
  EXPECT_NEAR(lo.x() + hi.x(), 0.0, 1e-6);
  EXPECT_NEAR(lo.z() + hi.z(), 0.0, 1e-6);
  EXPECT_NEAR(report["garment"]["height_m"].get<double>(), hi.y() - lo.y(), 1e-6);
  EXPECT_EQ(report["units"], "m");
  EXPECT_EQ(report["version"], GG_VERSION);
  EXPECT_TRUE(report.contains("image_file_absolute"));
  EXPECT_TRUE(fs::path(report["image_file_absolute"].get<std::string>()).is_absolute());
  EXPECT_EQ(report["garment"]["openings"].size(), 4u);
  // Normals on every face of the OBJ; the GLB welds back onto the OBJ's vertices exactly.
  ASSERT_TRUE(result.has_normals());
  const gg::TriMesh glb = gg::read_mesh(o.out / "garment.glb");
  EXPECT_EQ(glb.F, result.F);
  EXPECT_LT((glb.V - result.V).cwiseAbs().maxCoeff(), 1e-5);
  ASSERT_TRUE(glb.has_normals());
  EXPECT_TRUE(fs::exists(o.out / "renders/overlay.png"));
  const std::string html = gg::read_text_file(o.out / "report.html");
  EXPECT_NE(html.find("GarmentViewer"), std::string::npos);
  EXPECT_NE(html.find("<polygon points="), std::string::npos);
  // The Khronos validator: no errors, no warnings.
  const fs::path tools = fs::path(GG_SOURCE_DIR) / "tools";
  // make deps installs it; a missing validator fails here rather than skipping the check.
  const fs::path validator = fs::path(GG_SOURCE_DIR) / "node_modules/gltf-validator/package.json";
  EXPECT_TRUE(fs::exists(validator)) << "run make deps";
  if (fs::exists(validator)) {
    const std::string cmd = "node \"" + (tools / "validate_gltf.mjs").string() + "\" \"" +
                            (o.out / "garment.glb").string() + "\" > \"" + (d / "validator.txt").string() + "\" 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    const std::string out = gg::read_text_file(d / "validator.txt");
    EXPECT_NE(out.find("numErrors=0 numWarnings=0"), std::string::npos) << out;
    fs::remove(d / "validator.txt");
  }
  // The report on disk is the one computed in memory, written once.
  EXPECT_EQ(nlohmann::json::parse(gg::read_text_file(o.out / "report.json")), report);
  fs::remove_all(d);
}

TEST(Generate, StagesReturnValuesAndWriteNothing) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const fs::path d = temp_dir("stages");
  gg::write_png(gg::make_example_photo("dress", 200), d / "photo.png");
  gg::GenerateOptions o;
  o.image = d / "photo.png";
  o.template_spec = "auto";
  o.out = d / "out";
  o.deform.iterations = 20;
  o.deform.mesh_samples = o.deform.guide_samples = 1000;
  o.deform.views = 1;
  o.deform.view_size = 64;
  o.silhouette_side = 96;
  o.texture_size = 64;
  fs::create_directories(d / "scratch");
  const gg::GenerateResult g = gg::run_generate(o, d / "scratch");
  EXPECT_FALSE(fs::exists(o.out));
  EXPECT_TRUE(fs::is_empty(d / "scratch"));
  EXPECT_EQ(g.mask.mask.size(), cv::Size(160, 200));
  EXPECT_EQ(g.templ.name, "sleeveless-dress");
  ASSERT_TRUE(g.templ.ranking.is_array());
  EXPECT_EQ(g.templ.ranking[0]["template"].get<std::string>(), "sleeveless-dress");
  EXPECT_EQ(g.deformation.garment.F, g.templ.mesh.F);
  EXPECT_EQ(g.deformation.garment.V, g.deformation.result.V);
  ASSERT_TRUE(g.texture.has_value());
  EXPECT_EQ(g.texture->texture.size(), cv::Size(64, 64));
  const double iou = g.fit["silhouette_iou"].get<double>();
  EXPECT_GT(iou, 0.5);
  EXPECT_LE(iou, 1.0);
  const nlohmann::json r = gg::generate_report(o, g);
  EXPECT_EQ(r["template"], "sleeveless-dress");
  EXPECT_EQ(r["template_choice"]["template"], "sleeveless-dress");
  EXPECT_EQ(r["template_choice"]["runner_up"], g.templ.ranking[1]["template"]);
  EXPECT_LE(r["template_choice"]["runner_up_score"].get<double>(), r["template_choice"]["score"].get<double>());
  EXPECT_EQ(r["fit"], g.fit);
  EXPECT_EQ(r["iterations_run"].get<int>(), 20);
  fs::remove_all(d);
}

TEST(Generate, BadImageLeavesNoOutput) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const fs::path d = temp_dir("blank");
  gg::write_png(cv::Mat(200, 160, CV_8UC3, cv::Scalar(250, 250, 250)), d / "blank.png");
  gg::GenerateOptions o;
  o.image = d / "blank.png";
  o.out = d / "out";
  EXPECT_THROW(gg::generate_garment(o), gg::InvalidInputError);
  EXPECT_FALSE(fs::exists(o.out));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(d)) (void)e, ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(d);
}

TEST(TemplateLibrary, AutoSelectionPrefersTheMatchingKind) {
  const cv::Mat tee = drawn_mask(gg::make_example_photo("tshirt", 300));
  const std::string first = gg::rank_library_templates(tee).front().name;
  // Short sleeves: the t-shirt dress at its shortest is the known near-tie (test_template_choice.cpp).
  EXPECT_TRUE(first == "t-shirt" || first == "polo-shirt" || first == "t-shirt-dress") << first;
  const cv::Mat dress = drawn_mask(gg::make_example_photo("dress", 300));
  EXPECT_EQ(gg::rank_library_templates(dress).front().name, "sleeveless-dress");
  EXPECT_THROW(gg::builtin_template("cape"), gg::InvalidInputError);
}

TEST(Generate, GuideContradictingTheTemplateIsReported) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const fs::path d = temp_dir("contradiction");
  const cv::Mat photo = gg::make_example_photo("dress", 200);
  gg::write_png(photo, d / "photo.png");
  // A guide far wider than tall, for a dress template that is far taller than wide.
  gg::write_mesh(gg::make_loft({{0.0, 2.0, 0.2}, {0.3, 2.2, 0.25}, {0.6, 1.8, 0.2}}, 24, 2),
                 d / "wide.obj");
  gg::GenerateOptions o;
  o.image = d / "photo.png";
  o.template_spec = "dress";
  o.guide = d / "wide.obj";
  o.out = d / "out";
  o.deform.iterations = 5;
  o.texture_size = 0;
  const nlohmann::json report = gg::generate_garment(o);
  bool contradiction = false;
  for (const auto& w : report["warnings"]) {
    contradiction |= w.get<std::string>().find("contradicts") != std::string::npos;
  }
  EXPECT_TRUE(contradiction) << report["warnings"].dump();
  fs::remove_all(d);
}

TEST(Generate, RepackedUvsFillTheAtlasAtOneDensity) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const fs::path d = temp_dir("repack");
  gg::write_png(gg::make_example_photo("tshirt", 256), d / "photo.png");
  gg::GenerateOptions o;
  o.image = d / "photo.png";
  o.template_spec = "tshirt";
  o.out = d / "out";
  o.deform.iterations = 30;
  o.deform.mesh_samples = o.deform.guide_samples = 1000;
  o.deform.views = 1;
  o.deform.view_size = 64;
  o.silhouette_side = 96;
  o.texture_size = 256;
  o.repack_uvs = true;
  o.repack_padding = 6;
  const nlohmann::json report = gg::generate_garment(o);
  const auto& layout = report["uv_layout"];
  EXPECT_EQ(layout["source"], "repacked");
  EXPECT_EQ(layout["padding_texels"], 6);
  const double before = layout["template_uv_coverage"].get<double>(), after = layout["uv_coverage"].get<double>();
  EXPECT_GT(after, 1.5 * before) << "the built-in T-shirt's panels use about a fifth of the atlas";
  EXPECT_NEAR(report["texture"]["uv_coverage"].get<double>(), after, 1e-9);
  const auto& range = report["texture"]["texel_density_range_px_per_m"];
  EXPECT_LT(range[1].get<double>() / range[0].get<double>(), 1.001) << "one density for every island";

  // The written garment carries the new UVs (same faces and UV indexing, coordinates in the atlas).
  const gg::TriMesh templ = gg::builtin_template("tshirt");
  const gg::TriMesh result = gg::read_mesh(o.out / "garment.obj");
  ASSERT_EQ(result.FUV, templ.FUV);
  EXPECT_GT((result.UV - templ.UV).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_GE(result.UV.minCoeff(), 0.0);
  EXPECT_LE(result.UV.maxCoeff(), 1.0);
  const gg::TriMesh glb = gg::read_mesh(o.out / "garment.glb");
  ASSERT_TRUE(glb.has_uvs());
  // Blender shades an OBJ face smooth only in a smoothing group, and names the object by `o`.
  const std::string obj = gg::read_text_file(o.out / "garment.obj");
  EXPECT_NE(obj.find("\no garment\n"), std::string::npos);
  EXPECT_NE(obj.find("\ns 1\n"), std::string::npos);
  EXPECT_NE(gg::read_text_file(o.out / "report.html").find("were repacked"), std::string::npos);
  fs::remove_all(d);
}
