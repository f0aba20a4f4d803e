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
  MatX3d joints(const Eigen::VectorXd& shape, const std::vector<Eigen::Vector3d>& pose) const override {
    BodyShape s = b_.shape;
    s.chest_girth = shape[0];
    s.waist_girth = shape[1];
    MatX3d V, J;
    reshape(b_, s, V, J);
    std::vector<Eigen::Matrix3d> R;
    for (const auto& r : pose) R.push_back(rodrigues(r));
    return posed_joints(forward_kinematics(J, b_.skeleton.parents, R));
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

// The coarse body with more of its joints free (e.g. the spine, the neck).
class CoarseBodyFreeing : public CoarseBody {
 public:
  explicit CoarseBodyFreeing(std::vector<std::string> joints) : extra_(std::move(joints)) {}
  std::vector<int> fit_joints() const override {
    std::vector<int> j = CoarseBody::fit_joints();
    for (const std::string& name : extra_) j.push_back(skeleton().find(name));
    return j;
  }

 private:
  std::vector<std::string> extra_;
};

TEST(Fit, JointLimitsKeepTheSpineFromTwisting) {
  static const CoarseBodyFreeing body({"spine", "chest"});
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

// A top with loose short sleeves made on the posed body: faces of the body between the hips and
// the neck, without the forearms and hands (the sleeves end about the elbows); the torso 6 mm
// outside the body, the sleeves `sleeve_offset` outside (wider than the fit's robust scale, so
// their surface hardly tells the Chamfer term where the arm is).
TriMesh loose_sleeved_top(const CoarseBody& body, const MatX3d& W, double sleeve_offset) {
  const MatX3i& F = body.faces();
  const MatX3d N = normals(W, F);
  const Skeleton& sk = body.skeleton();
  const Eigen::MatrixXd& Wt = body.body().W;
  const double y0 = W.col(1).minCoeff(), h = W.col(1).maxCoeff() - y0;
  auto weight = [&](int v, std::initializer_list<const char*> names) {
    double s = 0;
    for (const char* n : names) s += Wt(v, sk.find(n));
    return s;
  };
  std::vector<char> keep(static_cast<size_t>(W.rows()));
  for (int v = 0; v < W.rows(); ++v) {
    const double y = (W(v, 1) - y0) / h;
    keep[static_cast<size_t>(v)] =
        y > 0.55 && y < 0.86 &&
        weight(v, {"left_elbow", "left_wrist", "right_elbow", "right_wrist"}) < 0.5;
  }
  std::vector<Eigen::Vector3i> faces;
  for (int f = 0; f < F.rows(); ++f) {
    if (keep[static_cast<size_t>(F(f, 0))] && keep[static_cast<size_t>(F(f, 1))] && keep[static_cast<size_t>(F(f, 2))]) {
      faces.push_back(F.row(f).transpose());
    }
  }
  TriMesh m;
  m.V = W;
  for (int v = 0; v < W.rows(); ++v) {
    const double arm = weight(v, {"left_shoulder", "right_shoulder"});
    m.V.row(v) += (arm > 0.5 ? sleeve_offset : 0.006) * N.row(v);
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t k = 0; k < faces.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) = faces[k].transpose();
  // Drop the vertices no face uses.
  std::vector<int> map(static_cast<size_t>(W.rows()), -1);
  int n = 0;
  for (int f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      int& id = map[static_cast<size_t>(m.F(f, k))];
      if (id < 0) id = n++;
    }
  }
  MatX3d V(n, 3);
  for (int v = 0; v < W.rows(); ++v) {
    if (map[static_cast<size_t>(v)] >= 0) V.row(map[static_cast<size_t>(v)]) = m.V.row(v);
  }
  for (int f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) m.F(f, k) = map[static_cast<size_t>(m.F(f, k))];
  }
  m.V = V;
  return m;
}

TEST(Fit, ArmsGoIntoTheSleevesAtTheirAngle) {
  // The truth: the left arm raised 22 degrees, the right 16 degrees from the A-pose. The sleeves
  // are loose (5 cm off the arm), so the Chamfer term alone leaves the arms near the A-pose; the
  // sleeve term puts them through the sleeve openings along the sleeves.
  const CoarseBody& body = coarse_body();
  const Skeleton& sk = body.skeleton();
  std::vector<Eigen::Vector3d> pose(static_cast<size_t>(sk.num_joints()), Eigen::Vector3d::Zero());
  pose[static_cast<size_t>(sk.find("left_shoulder"))] = Eigen::Vector3d(0, 0, 22 * kDeg);
  pose[static_cast<size_t>(sk.find("right_shoulder"))] = Eigen::Vector3d(0, 0, -16 * kDeg);
  const MatX3d W = body.vertices(body.shape_start(), pose);
  const TriMesh top = loose_sleeved_top(body, W, 0.05);
  const auto sleeves = find_sleeves(top.V, top.F);
  ASSERT_EQ(sleeves.size(), 2u);
  EXPECT_TRUE(sleeves[0].left);
  EXPECT_FALSE(sleeves[1].left);
  for (const auto& s : sleeves) EXPECT_TRUE(s.sleeve);

  FitOptions o;
  o.rigid_iterations = 6;
  o.pose_shape_iterations = 10;
  o.penetration_iterations = 2;
  o.fit_shape = false;
  const FitResult r = fit_body(body, top.V, top.F, o);
  ASSERT_EQ(r.sleeves.size(), 2u);
  const auto jz = [&](const FitResult& f, const char* n) { return f.pose[static_cast<size_t>(sk.find(n))].z(); };
  EXPECT_NEAR(jz(r, "left_shoulder"), 22 * kDeg, 4 * kDeg);
  EXPECT_NEAR(jz(r, "right_shoulder"), -16 * kDeg, 4 * kDeg);
  for (const auto& s : r.sleeves) {
    EXPECT_GT(s.distance_before, 0.03) << s.side;  // the A-pose arm misses the opening's centre
    EXPECT_LT(s.distance_after, 0.015) << s.side;
  }
  ASSERT_GE(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[2].name, "sleeves");

  // Without the sleeve term the same fit leaves at least one arm far from its sleeve's angle.
  o.sleeve_weight = 0;
  const FitResult chamfer = fit_body(body, top.V, top.F, o);
  EXPECT_TRUE(chamfer.sleeves.empty());
  const double err = std::max(std::abs(jz(chamfer, "left_shoulder") - 22 * kDeg),
                              std::abs(jz(chamfer, "right_shoulder") + 16 * kDeg));
  EXPECT_GT(err, 8 * kDeg);
}

TEST(Fit, NeckStaysNearUpright) {
  // A garment barely touches the neck, and a narrow neck opening pulled the head of a generated
  // T-shirt's body 25 degrees forward and 20 sideways. A hood-like top made on a body whose neck
  // leans 30 degrees forward and 25 sideways: the fit keeps the neck within its limits.
  static const CoarseBodyFreeing body({"neck"});
  const Skeleton& sk = body.skeleton();
  std::vector<Eigen::Vector3d> pose(static_cast<size_t>(sk.num_joints()), Eigen::Vector3d::Zero());
  const int neck = sk.find("neck");
  pose[static_cast<size_t>(neck)] = Eigen::Vector3d(30 * kDeg, 0, 25 * kDeg);
  const MatX3d W = body.vertices(body.shape_start(), pose);
  const MatX3d N = normals(W, body.faces());
  const double y0 = W.col(1).minCoeff(), h = W.col(1).maxCoeff() - y0;
  std::vector<int> keep;
  for (int i = 0; i < W.rows(); ++i) {
    if (W(i, 1) > y0 + 0.6 * h) keep.push_back(i);
  }
  MatX3d G(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t k = 0; k < keep.size(); ++k) G.row(static_cast<Eigen::Index>(k)) = W.row(keep[k]) + 0.006 * N.row(keep[k]);
  FitOptions o;
  o.rigid_iterations = 6;
  o.pose_shape_iterations = 12;
  o.penetration_iterations = 1;
  o.fit_shape = false;
  const FitResult limited = fit_body(body, G, MatX3i(), o);
  const JointLimit l = joint_limit("neck");
  EXPECT_LE(l.hi.maxCoeff(), 12 * kDeg);
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(limited.pose[static_cast<size_t>(neck)][k]), l.hi[k] + 1e-9) << k;
  // Without the limits the fit follows the leaning head well past them.
  o.joint_limits = false;
  const FitResult free = fit_body(body, G, MatX3i(), o);
  EXPECT_GT(free.pose[static_cast<size_t>(neck)].norm(), l.hi.norm() + 5 * kDeg);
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
