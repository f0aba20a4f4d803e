#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/guide/inflate.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"

namespace gg {
namespace {

// Every closed-surface property a guide must have; returns the report for further checks.
TopologyReport expect_closed_manifold(const TriMesh& m) {
  const TopologyReport r = analyze_topology(m.V, m.F);
  EXPECT_TRUE(r.boundary_loops.empty()) << r.boundary_loops.size() << " boundary loops";
  EXPECT_TRUE(r.boundary_edges.empty());
  EXPECT_TRUE(r.is_manifold()) << r.nonmanifold_edges.size() << " non-manifold edges, "
                               << r.nonmanifold_vertices.size() << " non-manifold vertices";
  EXPECT_TRUE(r.is_consistently_oriented());
  EXPECT_EQ(r.components.count, 1);
  EXPECT_TRUE(r.degenerate_faces.empty());
  EXPECT_TRUE(r.unreferenced_vertices.empty());
  EXPECT_TRUE(m.V.allFinite());
  return r;
}

// Signed volume by the divergence theorem: positive iff the normals point outward.
double signed_volume(const TriMesh& m) {
  double v = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

// Front-shell faces (all z >= 0) must keep a positive orientation in the xy plane: no folds.
int flipped_front_faces(const TriMesh& m) {
  int flipped = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    if (a.z() < 0 || b.z() < 0 || c.z() < 0) continue;
    const double cross = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (cross <= 0) ++flipped;
  }
  return flipped;
}

double extent(const TriMesh& m, int axis) {
  return m.V.col(axis).maxCoeff() - m.V.col(axis).minCoeff();
}

// Rim vertices: those with z == 0 (shared by both shells).
std::vector<int> rim_vertices(const TriMesh& m) {
  std::vector<int> rim;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.V(v, 2) == 0.0) rim.push_back(v);
  }
  return rim;
}

// Distance (pixels) from p to the mask's outline, the pixel edges between inside and outside.
double distance_to_outline(const cv::Mat& mask, double px, double py) {
  double best = 1e30;
  auto seg = [&](double x0, double y0, double x1, double y1) {
    const double dx = x1 - x0, dy = y1 - y0;
    const double t = std::clamp(((px - x0) * dx + (py - y0) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
    best = std::min(best, std::hypot(px - (x0 + t * dx), py - (y0 + t * dy)));
  };
  auto in = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<unsigned char>(y, x) > 127;
  };
  const int x_lo = std::max(0, static_cast<int>(px) - 4), x_hi = std::min(mask.cols, static_cast<int>(px) + 5);
  const int y_lo = std::max(0, static_cast<int>(py) - 4), y_hi = std::min(mask.rows, static_cast<int>(py) + 5);
  for (int y = y_lo - 1; y <= y_hi; ++y) {
    for (int x = x_lo - 1; x <= x_hi; ++x) {
      if (in(x, y) != in(x + 1, y)) seg(x + 1, y, x + 1, y + 1);
      if (in(x, y) != in(x, y + 1)) seg(x, y + 1, x + 1, y + 1);
    }
  }
  return best;
}

cv::Mat tshirt_mask() {
  cv::Mat mask = cv::Mat::zeros(220, 240, CV_8UC1);
  const std::vector<cv::Point> pts{{80, 30},  {100, 40}, {140, 40}, {160, 30}, {215, 70},
                                    {195, 105}, {165, 90}, {165, 200}, {75, 200}, {75, 90},
                                    {45, 105}, {25, 70}};
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255));
  return mask;
}

TEST(Inflate, DiskFollowsTheAnalyticProfile) {
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8UC1);
  cv::circle(mask, {100, 100}, 80, cv::Scalar(255), cv::FILLED);
  const InflateResult r = inflate_mask(mask);
  const TopologyReport t = expect_closed_manifold(r.mesh);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_GT(signed_volume(r.mesh), 0.0);
  EXPECT_EQ(flipped_front_faces(r.mesh), 0);

  const std::vector<int> rim = rim_vertices(r.mesh);
  double R = 0;
  for (int v : rim) R += r.mesh.V.row(v).head<2>().norm();
  R /= static_cast<double>(rim.size());
  EXPECT_NEAR(R, 80.5 / 80.5, 0.01);  // bounding box 161 px, radius ~80.5 px: R ~ 1
  const double z0 = r.mesh.V.col(2).maxCoeff();
  int checked = 0;
  double worst = 0;
  for (int v = 0; v < r.mesh.num_vertices(); ++v) {
    const double rr = r.mesh.V.row(v).head<2>().norm();
    if (r.mesh.V(v, 2) <= 0 || rr > 0.8 * R) continue;
    const double expected = std::sqrt(1.0 - rr * rr / (R * R));
    worst = std::max(worst, std::abs(r.mesh.V(v, 2) / z0 - expected));
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(worst, 0.03);
  // The back shell mirrors the front.
  EXPECT_NEAR(r.mesh.V.col(2).minCoeff(), -z0, 1e-12);
}

TEST(Inflate, DepthToWidthAndFrame) {
  cv::Mat mask = cv::Mat::zeros(150, 300, CV_8UC1);
  cv::rectangle(mask, cv::Rect(50, 30, 180, 100), cv::Scalar(255), cv::FILLED);
  for (double ratio : {0.2, 0.35, 0.6}) {
    InflateOptions o;
    o.depth_to_width = ratio;
    const InflateResult r = inflate_mask(mask, o);
    EXPECT_NEAR(extent(r.mesh, 2) / extent(r.mesh, 0), ratio, 0.02 * ratio);
  }
  const InflateResult r = inflate_mask(mask);
  // S = 90 (half of 180 px), centre (140, 80).
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(0, 0), 90.0);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(1, 1), -90.0);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(0, 2), 140.0);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(1, 2), 80.0);
  EXPECT_NEAR(extent(r.mesh, 0), 2.0, 0.02);
  EXPECT_NEAR(extent(r.mesh, 1), 2.0 * 100.0 / 180.0, 0.02);
  EXPECT_NEAR(r.mesh.V.col(0).maxCoeff() + r.mesh.V.col(0).minCoeff(), 0.0, 1e-9);
}

TEST(Inflate, TShirtIsAClosedSphereAndItsRimLiesOnTheOutline) {
  const cv::Mat mask = tshirt_mask();
  const InflateResult r = inflate_mask(mask);
  const TopologyReport t = expect_closed_manifold(r.mesh);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_GT(signed_volume(r.mesh), 0.0);
  EXPECT_EQ(flipped_front_faces(r.mesh), 0);
  // The grid triangles keep their shape in the image plane; in 3D the sqrt profile's infinite
  // slope at the rim stretches the first rings.
  MatX3d flat = r.mesh.V;
  flat.col(2).setZero();
  EXPECT_GE(summarize(triangle_min_angles(flat, r.mesh.F)).p01, 15.0);
  EXPECT_GE(analyze_quality(r.mesh.V, r.mesh.F).min_angle.p01, 8.0);

  const std::vector<int> rim = rim_vertices(r.mesh);
  ASSERT_GT(rim.size(), 300u);
  double worst = 0, mean = 0;
  for (int v : rim) {
    const Eigen::Vector2d p = r.pixel_from_xy * Eigen::Vector3d(r.mesh.V(v, 0), r.mesh.V(v, 1), 1.0);
    const double d = distance_to_outline(mask, p.x(), p.y());
    worst = std::max(worst, d);
    mean += d;
  }
  mean /= static_cast<double>(rim.size());
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(mean, 0.5);
}

TEST(Inflate, CoarseGridStaysClosedAndScalesWithTheGrid) {
  const cv::Mat mask = tshirt_mask();
  InflateOptions o;
  o.grid_side = 40;
  const InflateResult coarse = inflate_mask(mask, o);
  expect_closed_manifold(coarse.mesh);
  const InflateResult fine = inflate_mask(mask);
  EXPECT_GT(fine.mesh.num_faces(), 10 * coarse.mesh.num_faces());
  EXPECT_NEAR(extent(coarse.mesh, 2) / extent(coarse.mesh, 0), 0.35, 0.007);
  o.rim_smoothing = 0;  // the raw staircase is closed too
  expect_closed_manifold(inflate_mask(mask, o).mesh);
}

TEST(Inflate, HoleBecomesATunnelAndTinyHolesAreFilled) {
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8UC1);
  cv::rectangle(mask, cv::Rect(20, 20, 160, 160), cv::Scalar(255), cv::FILLED);
  cv::Mat with_hole = mask.clone();
  cv::rectangle(with_hole, cv::Rect(80, 70, 40, 60), cv::Scalar(0), cv::FILLED);
  const InflateResult r = inflate_mask(with_hole);
  const TopologyReport t = expect_closed_manifold(r.mesh);
  EXPECT_EQ(t.euler_characteristic, 0);  // genus 1
  // No surface over the hole: the rim runs around it.
  for (int v = 0; v < r.mesh.num_vertices(); ++v) {
    const Eigen::Vector2d p = r.pixel_from_xy * Eigen::Vector3d(r.mesh.V(v, 0), r.mesh.V(v, 1), 1.0);
    EXPECT_FALSE(p.x() > 81 && p.x() < 119 && p.y() > 71 && p.y() < 129) << p.transpose();
  }

  cv::Mat tiny_hole = mask.clone();
  cv::rectangle(tiny_hole, cv::Rect(100, 100, 2, 2), cv::Scalar(0), cv::FILLED);
  EXPECT_EQ(expect_closed_manifold(inflate_mask(tiny_hole).mesh).euler_characteristic, 2);
}

TEST(Inflate, ThinStrapsStayManifoldAndConnected) {
  for (int strap : {1, 2}) {
    cv::Mat mask = cv::Mat::zeros(120, 200, CV_8UC1);
    cv::rectangle(mask, cv::Rect(20, 20, 60, 80), cv::Scalar(255), cv::FILLED);
    cv::rectangle(mask, cv::Rect(120, 20, 60, 80), cv::Scalar(255), cv::FILLED);
    cv::rectangle(mask, cv::Rect(80, 50, 40, strap), cv::Scalar(255), cv::FILLED);
    const InflateResult r = inflate_mask(mask);
    SCOPED_TRACE(strap);
    const TopologyReport t = expect_closed_manifold(r.mesh);
    EXPECT_EQ(t.euler_characteristic, 2);
    EXPECT_GT(signed_volume(r.mesh), 0.0);
    EXPECT_EQ(flipped_front_faces(r.mesh), 0);
    EXPECT_NEAR(extent(r.mesh, 0), 2.0, 0.02);  // both blocks are there
    // The strap has some thickness: vertices in its middle are off the rim.
    double strap_z = 0;
    for (int v = 0; v < r.mesh.num_vertices(); ++v) {
      if (std::abs(r.mesh.V(v, 0)) < 0.1) strap_z = std::max(strap_z, r.mesh.V(v, 2));
    }
    EXPECT_GT(strap_z, 0.0);
  }
}

TEST(Inflate, DiagonalOnlyContactIsBridged) {
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8UC1);
  cv::rectangle(mask, cv::Rect(20, 20, 80, 80), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(100, 100, 80, 80), cv::Scalar(255), cv::FILLED);
  // A chain of diagonal-only pixels as well.
  for (int k = 0; k < 20; ++k) mask.at<unsigned char>(100 + k, 20 - k + 60) = 255;
  const InflateResult r = inflate_mask(mask);
  const TopologyReport t = expect_closed_manifold(r.mesh);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_NEAR(extent(r.mesh, 0), 2.0, 0.02);
  EXPECT_NEAR(extent(r.mesh, 1), 2.0, 0.02);
}

TEST(Inflate, OnlyTheLargestComponentIsUsed) {
  cv::Mat mask = cv::Mat::zeros(200, 300, CV_8UC1);
  cv::rectangle(mask, cv::Rect(10, 10, 40, 40), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(100, 50, 150, 100), cv::Scalar(255), cv::FILLED);
  const InflateResult r = inflate_mask(mask);
  expect_closed_manifold(r.mesh);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(0, 2), 175.0);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(1, 2), 100.0);
  EXPECT_DOUBLE_EQ(r.pixel_from_xy(0, 0), 75.0);
}

TEST(Inflate, RejectsEmptyTinyAndMalformedInput) {
  EXPECT_THROW(inflate_mask(cv::Mat()), InvalidInputError);
  EXPECT_THROW(inflate_mask(cv::Mat::zeros(50, 50, CV_8UC1)), InvalidInputError);
  cv::Mat speck = cv::Mat::zeros(50, 50, CV_8UC1);
  cv::rectangle(speck, cv::Rect(10, 10, 3, 3), cv::Scalar(255), cv::FILLED);
  EXPECT_THROW(inflate_mask(speck), InvalidInputError);  // 9 pixels
  cv::Mat gray = cv::Mat::zeros(50, 50, CV_8UC1);
  cv::rectangle(gray, cv::Rect(10, 10, 20, 20), cv::Scalar(100), cv::FILLED);
  EXPECT_THROW(inflate_mask(gray), InvalidInputError);  // nothing above 127
  cv::Mat line = cv::Mat::zeros(50, 200, CV_8UC1);
  cv::rectangle(line, cv::Rect(10, 10, 150, 1), cv::Scalar(255), cv::FILLED);
  InflateOptions coarse;
  coarse.grid_side = 20;
  EXPECT_THROW(inflate_mask(line, coarse), InvalidInputError);  // 150 px, 0.13 cell tall
  EXPECT_THROW(inflate_mask(cv::Mat::zeros(50, 50, CV_32FC1)), InvalidInputError);
  cv::Mat ok = cv::Mat::zeros(50, 50, CV_8UC1);
  cv::rectangle(ok, cv::Rect(10, 10, 20, 20), cv::Scalar(255), cv::FILLED);
  EXPECT_NO_THROW(inflate_mask(ok));
  InflateOptions bad;
  bad.depth_to_width = 0;
  EXPECT_THROW(inflate_mask(ok, bad), InvalidInputError);
  bad = {};
  bad.grid_side = 4;
  EXPECT_THROW(inflate_mask(ok, bad), InvalidInputError);
  bad = {};
  bad.rim_smoothing = -1;
  EXPECT_THROW(inflate_mask(ok, bad), InvalidInputError);
  try {
    inflate_mask(cv::Mat::zeros(50, 50, CV_8UC1));
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("inflate_mask:", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace gg
