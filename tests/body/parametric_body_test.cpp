#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "gg/body/girth.h"
#include "gg/body/lbs.h"
#include "gg/body/parametric_body.h"
#include "gg/core/errors.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"

namespace gg::body {
namespace {

const ParametricBody& default_body() {
  static const ParametricBody b = make_parametric_body(BodyShape{});
  return b;
}

BodyShape other_shape() {
  BodyShape s;
  s.height = 1.86;
  s.shoulder_width = 0.44;
  s.chest_girth = 1.10;
  s.waist_girth = 0.98;
  s.hip_girth = 1.06;
  s.arm_length = 0.62;
  s.leg_length = 0.88;
  return s;
}

const ParametricBody& other_body() {
  static const ParametricBody b = make_parametric_body(other_shape());
  return b;
}

void expect_clean_body(const MatX3d& V, const MatX3i& F, const char* what) {
  SCOPED_TRACE(what);
  const TopologyReport t = analyze_topology(V, F);
  EXPECT_TRUE(t.is_manifold());
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_TRUE(t.boundary_edges.empty());
  EXPECT_EQ(t.components.count, 1);
  EXPECT_EQ(t.euler_characteristic, 2);  // a sphere: one closed piece without handles
  EXPECT_TRUE(t.degenerate_faces.empty());
  EXPECT_GE(F.rows(), 10000);
  EXPECT_LE(F.rows(), 20000);
  const QualityReport q = analyze_quality(V, F);
  EXPECT_GE(q.min_angle.p01, 25.0);
  EXPECT_TRUE(V.allFinite());
}

// Outward orientation: positive signed volume.
double signed_volume(const MatX3d& V, const MatX3i& F) {
  double vol = 0;
  for (int i = 0; i < F.rows(); ++i) {
    const Eigen::Vector3d a = V.row(F(i, 0)), b = V.row(F(i, 1)), c = V.row(F(i, 2));
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

TEST(ParametricBody, DefaultMeshIsClosedManifoldOnePieceWellShaped) {
  const ParametricBody& b = default_body();
  expect_clean_body(b.mesh.V, b.mesh.F, "A-pose");
  const double vol = signed_volume(b.mesh.V, b.mesh.F);
  EXPECT_GT(vol, 0.04);  // outward, and a plausible adult volume (m^3)
  EXPECT_LT(vol, 0.12);
  const auto pose = body_pose(b.skeleton, "t");
  const MatX3d T = pose_vertices(b.mesh.V, b.skeleton.J, b.skeleton.parents, b.W, pose);
  expect_clean_body(T, b.mesh.F, "T-pose");
}

TEST(ParametricBody, HeightFeetAndFacing) {
  for (const ParametricBody* b : {&default_body(), &other_body()}) {
    const MatX3d& V = b->mesh.V;
    EXPECT_NEAR(V.col(1).minCoeff(), 0.0, 0.003);
    EXPECT_NEAR(V.col(1).maxCoeff(), b->shape.height, 0.004);
    // Toes point to +Z: the feet reach further forward than back.
    EXPECT_GT(V.col(2).maxCoeff(), -V.col(2).minCoeff());
    // Left (+x) and right halves mirror each other.
    EXPECT_NEAR(V.col(0).maxCoeff(), -V.col(0).minCoeff(), 0.003);
  }
}

TEST(ParametricBody, GirthsMeasuredOnTheMeshMatchTheParameters) {
  for (const ParametricBody* b : {&default_body(), &other_body()}) {
    const BodyImplicit imp(b->shape, b->calibration);
    const auto levels = imp.girth_levels();
    const double want[3] = {b->shape.chest_girth, b->shape.waist_girth, b->shape.hip_girth};
    for (int k = 0; k < 3; ++k) {
      const double g = mesh_girth(b->mesh.V, b->mesh.F, levels[k], imp.torso_centre(levels[k]));
      EXPECT_NEAR(g / want[k], 1.0, 0.01) << "girth " << k << " measured " << g;
    }
  }
}

TEST(ParametricBody, SkeletonFollowsTheLengths) {
  const ParametricBody& b = other_body();
  const Skeleton& sk = b.skeleton;
  auto J = [&](const char* n) { return Eigen::Vector3d(sk.J.row(sk.find(n))); };
  EXPECT_NEAR((J("left_shoulder") - J("right_shoulder")).norm(), b.shape.shoulder_width, 1e-9);
  EXPECT_NEAR((J("left_elbow") - J("left_shoulder")).norm() + (J("left_wrist") - J("left_elbow")).norm(),
              b.shape.arm_length, 1e-9);
  EXPECT_NEAR((J("right_knee") - J("right_hip")).norm() + (J("right_ankle") - J("right_knee")).norm(),
              b.shape.leg_length, 1e-9);
  for (int j = 0; j < sk.num_joints(); ++j) EXPECT_LT(sk.parents[static_cast<size_t>(j)], j);
  for (const char* n : {"pelvis", "spine", "chest", "neck", "head", "left_clavicle", "left_shoulder",
                        "left_elbow", "left_wrist", "right_hip", "right_knee", "right_ankle"}) {
    EXPECT_GE(sk.find(n), 0) << n;
  }
}

TEST(ParametricBody, WeightsArePartitionsOfUnity) {
  const ParametricBody& b = default_body();
  EXPECT_LT((b.W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-9);
  EXPECT_GE(b.W.minCoeff(), 0.0);
  // A vertex at the tip of the left hand follows the left wrist.
  Eigen::Index tip;
  b.mesh.V.col(0).maxCoeff(&tip);
  EXPECT_GT(b.W(tip, b.skeleton.find("left_wrist")), 0.9);
}

TEST(ParametricBody, TPoseRaisesTheArmsToTheHorizontal) {
  const ParametricBody& b = default_body();
  const auto pose = body_pose(b.skeleton, "t");
  std::vector<Eigen::Matrix3d> R;
  for (const auto& r : pose) R.push_back(rodrigues(r));
  const MatX3d P = posed_joints(forward_kinematics(b.skeleton.J, b.skeleton.parents, R));
  const int s = b.skeleton.find("left_shoulder"), w = b.skeleton.find("left_wrist");
  EXPECT_NEAR(P(w, 1), P(s, 1), 1e-9);
  EXPECT_NEAR(P(w, 0) - P(s, 0), b.shape.arm_length, 1e-9);
  const int a = b.skeleton.find("right_ankle"), h = b.skeleton.find("right_hip");
  EXPECT_NEAR(P(a, 0), P(h, 0), 1e-9);
  // The skinned hand tip ends near the horizontal too.
  const MatX3d T = pose_vertices(b.mesh.V, b.skeleton.J, b.skeleton.parents, b.W, pose);
  Eigen::Index tip;
  T.col(0).maxCoeff(&tip);
  EXPECT_NEAR(T(tip, 1), P(s, 1), 0.05);
  EXPECT_GT(T(tip, 0), P(w, 0) + 0.1);
}

TEST(ParametricBody, ReshapeIsExactOnTheTemplateShapeAndMeasuresTheNewShape) {
  const ParametricBody& b = default_body();
  MatX3d V, J;
  reshape(b, b.shape, V, J);
  EXPECT_LT((V - b.mesh.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((J - b.skeleton.J).cwiseAbs().maxCoeff(), 1e-12);
  const BodyShape s = other_shape();
  reshape(b, s, V, J);
  const BodyImplicit imp(s, b.calibration);
  const auto levels = imp.girth_levels();
  const double want[3] = {s.chest_girth, s.waist_girth, s.hip_girth};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(mesh_girth(V, b.mesh.F, levels[k], imp.torso_centre(levels[k])) / want[k], 1.0, 0.02);
  }
  EXPECT_NEAR(V.col(1).maxCoeff(), s.height, 0.01);
}

TEST(ParametricBody, RejectsUnknownAndOutOfRangeParameters) {
  BodyShape s;
  EXPECT_THROW(set_shape_parameter(s, "wingspan", 1.0), InvalidInputError);
  EXPECT_THROW(set_shape_parameter(s, "height", 4.0), InvalidInputError);
  set_shape_parameter(s, "height", 1.80);
  EXPECT_EQ(s.height, 1.80);
  EXPECT_THROW(body_pose(default_body().skeleton, "x"), InvalidInputError);
}

TEST(Girth, ConvexHullPerimeterOfASquareWithInnerPoints) {
  std::vector<Eigen::Vector2d> p = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.7}};
  EXPECT_NEAR(convex_hull_perimeter(p), 4.0, 1e-12);
}

TEST(Lbs, RodriguesIsARotationAndMatchesTheAxisAngle) {
  const Eigen::Vector3d r(0.3, -0.5, 0.8);
  const Eigen::Matrix3d R = rodrigues(r);
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Eigen::AngleAxisd aa(r.norm(), r.normalized());
  EXPECT_LT((R - aa.toRotationMatrix()).norm(), 1e-12);
  EXPECT_LT((R * r - r).norm(), 1e-12);  // the axis is fixed
}

}  // namespace
}  // namespace gg::body
