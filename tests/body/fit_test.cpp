// Fitting recovers a body that was posed, reshaped, scaled, rotated and moved by known amounts.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "gg/body/fit.h"
#include "gg/body/girth.h"
#include "gg/body/joint_limits.h"
#include "gg/body/lbs.h"
#include "gg/body/parametric_body.h"
#include "gg/io/mesh_io.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/weld.h"
#include "test_temp_dir.h"

namespace gg::body {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The default body with a coarser mesh keeps the test fast; the model is the same.
class CoarseBody : public PosableBody {
 public:
  CoarseBody() : b_(make_parametric_body(BodyShape{}, coarse())) {}
  static BodyMeshOptions coarse() {
    BodyMeshOptions o;
    o.edge_scale = 2.0;
    return o;
  }
  std::string kind() const override { return "parametric"; }
  const MatX3i& faces() const override { return b_.mesh.F; }
  std::vector<std::string> shape_names() const override { return {"chest_girth", "waist_girth"}; }
  Eigen::VectorXd shape_start() const override { return Eigen::Vector2d(b_.shape.chest_girth, b_.shape.waist_girth); }
  Eigen::VectorXd shape_scale() const override { return Eigen::Vector2d(0.15, 0.15); }
  Eigen::VectorXd shape_min() const override { return Eigen::Vector2d(0.7, 0.55); }
  Eigen::VectorXd shape_max() const override { return Eigen::Vector2d(1.4, 1.4); }
  const Skeleton& skeleton() const override { return b_.skeleton; }
  std::vector<int> fit_joints() const override {
    return {b_.skeleton.find("left_shoulder"), b_.skeleton.find("right_shoulder"),
            b_.skeleton.find("left_elbow"), b_.skeleton.find("right_elbow")};
  }
  MatX3d vertices(const Eigen::VectorXd& shape, const std::vector<Eigen::Vector3d>& pose) const override {
    BodyShape s = b_.shape;
    s.chest_girth = shape[0];
    s.waist_girth = shape[1];
    MatX3d V, J;
    reshape(b_, s, V, J);
    return pose_vertices(V, J, b_.skeleton.parents, b_.W, pose);
  }
  const ParametricBody& body() const { return b_; }

 private:
  ParametricBody b_;
};

const CoarseBody& coarse_body() {
  static const CoarseBody b;
  return b;
}

MatX3d normals(const MatX3d& V, const MatX3i& F) {
  MatX3d N = MatX3d::Zero(V.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  N.rowwise().normalize();
  return N;
}

// The "garment" of a fit test: the body's upper torso and arms (55% to 84.5% of its height), 6 mm
// outside its surface (a tight top).
MatX3d tight_top(const MatX3d& W, const MatX3i& F) {
  const MatX3d N = normals(W, F);
  const double lo = W.col(1).minCoeff() + 0.55 * (W.col(1).maxCoeff() - W.col(1).minCoeff());
  const double hi = W.col(1).minCoeff() + 0.845 * (W.col(1).maxCoeff() - W.col(1).minCoeff());
  std::vector<int> keep;
  for (int i = 0; i < W.rows(); ++i) {
    if (W(i, 1) > lo && W(i, 1) < hi) keep.push_back(i);
  }
  MatX3d G(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t k = 0; k < keep.size(); ++k) G.row(static_cast<Eigen::Index>(k)) = W.row(keep[k]) + 0.006 * N.row(keep[k]);
  return G;
}

TEST(Fit, RecoversKnownScalePlacementPoseAndShape) {
  const CoarseBody& body = coarse_body();
  const Skeleton& sk = body.skeleton();
  // The truth: chest +8 cm, waist +6 cm, arms lowered 10 / 6 degrees, elbows bent, scaled 1.04,
  // turned 4 degrees about Y and moved.
  const Eigen::Vector2d shape_true(1.04, 0.86);
  std::vector<Eigen::Vector3d> pose(static_cast<size_t>(sk.num_joints()), Eigen::Vector3d::Zero());
  pose[static_cast<size_t>(sk.find("left_shoulder"))] = Eigen::Vector3d(0, 0, -10 * kDeg);
  pose[static_cast<size_t>(sk.find("right_shoulder"))] = Eigen::Vector3d(0, 0, 6 * kDeg);
  pose[static_cast<size_t>(sk.find("left_elbow"))] = Eigen::Vector3d(0, 15 * kDeg, 0);
  const double s_true = 1.04;
  const Eigen::Matrix3d R_true = Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t_true(0.03, -0.02, 0.015);
  MatX3d B = body.vertices(shape_true, pose);
  MatX3d W = (s_true * B * R_true.transpose()).eval();
  W.rowwise() += t_true.transpose();
  // The "garment": the posed body's upper torso and arms, 6 mm outside its surface (a tight top).
  const MatX3d G = tight_top(W, body.faces());

  FitOptions o;
  o.margin = 0.006;
  o.rigid_iterations = 12;
  o.pose_shape_iterations = 12;
  o.penetration_iterations = 4;
  const FitResult r = fit_body(body, G, MatX3i(), o);

  EXPECT_NEAR(r.scale, s_true, 0.015);
  EXPECT_LT((r.t - t_true).norm(), 0.015);
  EXPECT_LT(Eigen::AngleAxisd(r.R * R_true.transpose()).angle(), 1.5 * kDeg);
  EXPECT_NEAR(r.shape[0], shape_true[0], 0.03);
  EXPECT_NEAR(r.shape[1], shape_true[1], 0.03);
  const auto jz = [&](const char* n) { return r.pose[static_cast<size_t>(sk.find(n))].z(); };
  EXPECT_NEAR(jz("left_shoulder"), -10 * kDeg, 3 * kDeg);
  EXPECT_NEAR(jz("right_shoulder"), 6 * kDeg, 3 * kDeg);
  // Every stage leaves the garment closer; at the end almost nothing is inside.
  ASSERT_EQ(r.stages.size(), 4u);
  for (const FitStage& s : r.stages) EXPECT_LE(s.energy_after, s.energy_before);
  EXPECT_LT(r.stages.back().energy_after, 0.25 * r.stages[1].energy_before);
  // The garment ends about the margin (6 mm) away from the body.
  EXPECT_NEAR(r.stages.back().after.median_distance, 0.006, 0.002);
  EXPECT_LT(r.stages.back().after.penetrating_fraction, 0.02);
}

// The coarse body with its spine free as well.
class CoarseBodyWithSpine : public CoarseBody {
 public:
  std::vector<int> fit_joints() const override {
    std::vector<int> j = CoarseBody::fit_joints();
    j.push_back(skeleton().find("spine"));
    j.push_back(skeleton().find("chest"));
    return j;
  }
};

TEST(Fit, JointLimitsKeepTheSpineFromTwisting) {
  static const CoarseBodyWithSpine body;
  const Skeleton& sk = body.skeleton();
  // A top made on a body whose chest is twisted 45 degrees about the vertical and bent 25 degrees
  // sideways: a fit that follows it turns the spine past anything a person standing in a garment
  // shows.
  std::vector<Eigen::Vector3d> pose(static_cast<size_t>(sk.num_joints()), Eigen::Vector3d::Zero());
  const int spine = sk.find("spine"), chest = sk.find("chest");
  pose[static_cast<size_t>(chest)] = Eigen::Vector3d(0, 45 * kDeg, 25 * kDeg);
  const MatX3d W = body.vertices(body.shape_start(), pose);
  const MatX3d G = tight_top(W, body.faces());
  FitOptions o;
  o.rigid_iterations = 8;
  o.pose_shape_iterations = 20;
  o.penetration_iterations = 2;
  o.fit_shape = false;
  const FitResult limited = fit_body(body, G, MatX3i(), o);
  const JointLimit ls = joint_limit("spine"), lc = joint_limit("chest");
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(limited.pose[static_cast<size_t>(spine)][k]), ls.hi[k] + 1e-9) << "spine axis " << k;
    EXPECT_LE(std::abs(limited.pose[static_cast<size_t>(chest)][k]), lc.hi[k] + 1e-9) << "chest axis " << k;
  }
  EXPECT_LE(ls.hi.y(), 10 * kDeg);  // twist: a few degrees per segment at most
  // Without the limits the same fit twists the upper body well past them (the garment tempts it;
  // measured: 27 degrees free, -0.4 limited).
  o.joint_limits = false;
  const FitResult free = fit_body(body, G, MatX3i(), o);
  const double twist_free = free.pose[static_cast<size_t>(spine)].y() + free.pose[static_cast<size_t>(chest)].y();
  const double twist_limited = limited.pose[static_cast<size_t>(spine)].y() + limited.pose[static_cast<size_t>(chest)].y();
  EXPECT_GT(twist_free, ls.hi.y() + lc.hi.y() + 5 * kDeg);
  EXPECT_LE(twist_limited, ls.hi.y() + lc.hi.y() + 1e-9);
}

TEST(Fit, PlainMeshBodyInCentimetresIsPlacedAndScaled) {
  const CoarseBody& body = coarse_body();
  TriMesh m;
  m.V = body.body().mesh.V * 100.0;  // centimetres, inferred by the unit rule
  m.F = body.faces();
  const std::filesystem::path p =
      gg::test::fresh_temp_dir("gg_fit_plain") / "body.obj";
  write_mesh(m, p);
  const auto plain = load_body(p.string());
  std::filesystem::remove_all(p.parent_path());
  ASSERT_EQ(plain->kind(), "mesh");
  EXPECT_TRUE(plain->shape_names().empty());
  const Eigen::Vector3d t_true(-0.02, 0.03, 0.01);
  MatX3d W = 1.03 * body.body().mesh.V;
  W.rowwise() += t_true.transpose();
  const MatX3d G = tight_top(W, body.faces());
  FitOptions o;
  o.rigid_iterations = 10;
  o.penetration_iterations = 3;
  const FitResult r = fit_body(*plain, G, MatX3i(), o);
  EXPECT_NEAR(r.scale, 1.03, 0.015);
  EXPECT_LT((r.t - t_true).norm(), 0.015);
  EXPECT_EQ(r.stages.size(), 3u);  // no pose/shape stage for a plain mesh
}

TEST(Fit, ScaleStaysWithinPlausibleAdultHeights) {
  // A tight top of the body scaled to 0.75 (1.28 m tall, a child's size) and one scaled to 1.25
  // (2.13 m): the fitted body stays within the height bounds, at the nearer bound.
  const CoarseBody& body = coarse_body();
  const double h = body.body().mesh.V.col(1).maxCoeff() - body.body().mesh.V.col(1).minCoeff();
  for (const double s_true : {0.75, 1.25}) {
    const MatX3d W = s_true * body.body().mesh.V;
    const MatX3d G = tight_top(W, body.faces());
    FitOptions o;
    o.fit_pose = false;
    o.fit_shape = false;
    o.rigid_iterations = 10;
    o.penetration_iterations = 2;
    const FitResult r = fit_body(body, G, MatX3i(), o);
    const double height = r.scale * h;
    EXPECT_GE(height, o.min_height - 1e-9) << s_true;
    EXPECT_LE(height, o.max_height + 1e-9) << s_true;
    EXPECT_NEAR(height, s_true < 1 ? o.min_height : o.max_height, 0.01) << s_true;
  }
}

TEST(Fit, OpeningsDecideWhereTheGarmentIsPlaced) {
  // Tops and dresses (narrow neck or straps above a wider body) hang from the shoulders; skirts
  // and trousers (the highest opening spans the garment) sit at the waist; a garment given
  // without faces has no openings and both placements are tried.
  const CoarseBody& body = coarse_body();
  FitOptions o;
  o.fit_pose = o.fit_shape = false;
  o.rigid_iterations = 1;
  o.penetration_iterations = 1;
  const struct {
    TriMesh mesh;
    const char* expected;
  } cases[] = {{make_tshirt_mesh({.edge_length = 0.05}), "shoulders"},
               {make_tshirt_dress_mesh({.edge_length = 0.05}), "shoulders"},
               {make_skirt_mesh({.edge_length = 0.05}), "waist"}};
  for (const auto& c : cases) {
    const WeldResult w = weld_positions(c.mesh.V, c.mesh.F);
    EXPECT_EQ(fit_body(body, w.V, w.F, o).placement, c.expected) << c.expected;
  }
  const WeldResult w = weld_positions(cases[0].mesh.V, cases[0].mesh.F);
  EXPECT_EQ(fit_body(body, w.V, MatX3i(), o).placement, "best of shoulders and waist");
}

TEST(Fit, MeasureCountsVerticesInside) {
  const CoarseBody& body = coarse_body();
  const MatX3d& V = body.body().mesh.V;
  const MatX3d N = normals(V, body.faces());
  MatX3d G(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) G.row(i) = V.row(i) + (i % 4 == 0 ? -0.003 : 0.003) * N.row(i);
  const FitMeasure m = measure_fit(V, body.faces(), G);
  EXPECT_NEAR(m.penetrating_fraction, 0.25, 0.01);
  EXPECT_NEAR(m.mean_distance, 0.003, 3e-4);
}

}  // namespace
}  // namespace gg::body
