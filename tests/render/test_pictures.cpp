#include <gtest/gtest.h>

#include "gg/core/errors.h"
#include "gg/mesh/primitives.h"
#include "gg/render/pictures.h"

namespace gg {
namespace {

TEST(Pictures, TurntableShowsTheMeshOnTheBackground) {
  const TriMesh s = make_icosphere(3.0, 3);  // normalised to radius 1 by the picture
  PictureOptions o;
  o.size = 64;
  const auto pics = render_turntable(s.V, s.F, 4, o);
  ASSERT_EQ(pics.size(), 4u);
  for (const cv::Mat& m : pics) {
    ASSERT_EQ(m.rows, 64);
    ASSERT_EQ(m.cols, 64);
    EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
    const cv::Vec3b c = m.at<cv::Vec3b>(32, 32);
    EXPECT_EQ(c[0], c[1]);  // gray
    EXPECT_LT(c[0], 235);   // the sphere, lit from the camera: bright but not background
    EXPECT_GT(c[0], 200);
  }
}

TEST(Pictures, WireframeIsColouredByQuality) {
  // Well-shaped icosphere triangles: green lines, no red.
  const TriMesh s = make_icosphere(1.0, 2);
  PictureOptions o;
  o.size = 96;
  o.wireframe = true;
  const cv::Mat m = render_turntable(s.V, s.F, 1, o)[0];
  int green = 0, red = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const cv::Vec3b c = m.at<cv::Vec3b>(y, x);
      green += c[1] > c[2] + 60 && c[1] > c[0] + 60;
      red += c[2] > c[1] + 60 && c[2] > c[0] + 60;
    }
  EXPECT_GT(green, 200);
  EXPECT_EQ(red, 0);
  // A sliver triangle is drawn red.
  MatX3d V(3, 3);
  V << -1, 0, 0, 1, 0, 0, 0, 0.1, 0;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  const cv::Mat r = render_turntable(V, F, 1, o)[0];
  int red2 = 0;
  for (int y = 0; y < r.rows; ++y)
    for (int x = 0; x < r.cols; ++x) {
      const cv::Vec3b c = r.at<cv::Vec3b>(y, x);
      red2 += c[2] > c[1] + 60 && c[2] > c[0] + 60;
    }
  EXPECT_GT(red2, 20);
}

TEST(Pictures, ContactSheetGrid) {
  std::vector<cv::Mat> imgs(5, cv::Mat(20, 30, CV_8UC3, cv::Scalar(0, 0, 0)));
  const cv::Mat sheet = make_contact_sheet(imgs, {"a", "b", "c", "d", "e"});
  EXPECT_EQ(sheet.cols, 3 * 30);
  EXPECT_EQ(sheet.rows, 2 * (20 + 16));
  EXPECT_EQ(sheet.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(sheet.at<cv::Vec3b>(36 + 5, 65), cv::Vec3b(255, 255, 255));  // empty 6th cell
  EXPECT_THROW(make_contact_sheet({}, {}), InvalidInputError);
  std::vector<cv::Mat> mixed = {cv::Mat(20, 30, CV_8UC3), cv::Mat(10, 30, CV_8UC3)};
  EXPECT_THROW(make_contact_sheet(mixed, {}), InvalidInputError);
}

}  // namespace
}  // namespace gg
