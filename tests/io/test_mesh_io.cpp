#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/io/gltf.h"
#include "gg/io/image_io.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/primitives.h"
#include "io/io_test_util.h"

namespace fs = std::filesystem;
using gg::test::TempDir;
using gg::test::write_bytes;

TEST(MeshIo, DispatchesOnExtensionCaseInsensitively) {
  TempDir dir;
  const gg::TriMesh m = gg::make_grid(1.0, 2.0, 4, 3);
  for (const char* name : {"a.obj", "B.OBJ", "c.ply", "d.Ply", "e.glb", "F.GLB"}) {
    gg::write_mesh(m, dir / name);
    const gg::TriMesh r = gg::read_mesh(dir / name);
    EXPECT_EQ(r.num_faces(), m.num_faces()) << name;
    EXPECT_GE(r.num_vertices(), m.num_vertices()) << name;
  }
  // The text formats keep exact values.
  EXPECT_TRUE((gg::read_mesh(dir / "a.obj").V.array() == m.V.array()).all());
  EXPECT_TRUE((gg::read_mesh(dir / "c.ply").V.array() == m.V.array()).all());
}

TEST(MeshIo, UnknownExtensionIsNamed) {
  TempDir dir;
  write_bytes(dir / "x.stl", "solid x\nendsolid x\n");
  GG_EXPECT_THROW_MSG(gg::read_mesh(dir / "x.stl"), gg::InvalidInputError,
                      "x.stl: unknown mesh format '.stl' (expected .obj, .ply, .gltf or .glb)");
  GG_EXPECT_THROW_MSG(gg::write_mesh(gg::make_grid(1, 1, 1, 1), dir / "y.stl"),
                      gg::InvalidInputError, "y.stl");
}

TEST(MeshIo, EmptyFilesAreRejectedForEveryFormat) {
  TempDir dir;
  for (const char* name : {"e.obj", "e.ply", "e.glb", "e.gltf"}) {
    write_bytes(dir / name, "");
    GG_EXPECT_THROW_MSG(gg::read_mesh(dir / name), gg::InvalidInputError, name);
  }
}

TEST(MeshIo, ObjWithInMemoryTextureWritesPngBeside) {
  TempDir dir;
  gg::MeshWriteOptions opt;
  opt.texture = cv::Mat(4, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  gg::write_mesh(gg::make_grid(1, 1, 2, 2), dir / "shirt.obj", opt);
  EXPECT_TRUE(fs::exists(dir / "shirt.png"));
  EXPECT_NE(gg::read_text_file(dir / "shirt.mtl").find("map_Kd shirt.png"), std::string::npos);
  const gg::TriMesh r = gg::read_mesh(dir / "shirt.obj");
  const cv::Mat img = gg::read_image(r.texture_path);
  EXPECT_EQ(img.at<cv::Vec3b>(1, 1), cv::Vec3b(10, 20, 30));
  // The GLB writer embeds the texture the mesh refers to.
  gg::write_mesh(r, dir / "shirt.glb");
  EXPECT_EQ(gg::read_gltf_base_color(dir / "shirt.glb").at<cv::Vec3b>(2, 2),
            cv::Vec3b(10, 20, 30));
}

TEST(ImageIo, PngRoundTripAndAlpha) {
  TempDir dir;
  cv::Mat rgba(5, 7, CV_8UC4, cv::Scalar(1, 2, 3, 128));
  gg::write_png(rgba, dir / "a.png");
  const cv::Mat back = gg::read_image_rgba(dir / "a.png");
  ASSERT_EQ(back.type(), CV_8UC4);
  EXPECT_EQ(cv::norm(back, rgba, cv::NORM_INF), 0.0);
  const cv::Mat bgr = gg::read_image(dir / "a.png");
  EXPECT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
  // A picture without alpha comes back opaque from read_image_rgba.
  gg::write_png(cv::Mat(3, 3, CV_8UC3, cv::Scalar(9, 9, 9)), dir / "b.png");
  EXPECT_EQ(gg::read_image_rgba(dir / "b.png").at<cv::Vec4b>(1, 1), cv::Vec4b(9, 9, 9, 255));
}

TEST(ImageIo, BadFilesNameThemselves) {
  TempDir dir;
  GG_EXPECT_THROW_MSG(gg::read_image(dir / "none.png"), gg::IoError, "none.png");
  GG_EXPECT_THROW_MSG(gg::read_image_rgba(dir / "none.png"), gg::IoError, "none.png");
  write_bytes(dir / "fake.png", "this is not an image");
  GG_EXPECT_THROW_MSG(gg::read_image(dir / "fake.png"), gg::InvalidInputError, "fake.png");
  GG_EXPECT_THROW_MSG(gg::write_png(cv::Mat(), dir / "empty.png"), gg::InvalidInputError, "empty.png");
}
