#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/deform/coarse_start.h"
#include "gg/deform/deform.h"
#include "gg/deform/deform_config.h"
#include "gg/deform/jacobian_deformer.h"
#include "gg/geometry/coarsen.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/quality.h"

namespace {

using gg::MatX3d;

struct Pair {
  gg::TriMesh fine, coarse;
};

Pair tshirt_and_coarse_copy() {
  Pair p;
  p.fine = gg::make_tshirt_mesh({.edge_length = 0.03});
  p.coarse = *gg::coarsen(p.fine.V, p.fine.F, 400);
  return p;
}

TEST(CoarseStart, CarriesTheTemplateUnchangedAndUnderASimilarity) {
  const Pair p = tshirt_and_coarse_copy();
  const MatX3d same = gg::carry_through_coarse(p.fine.V, p.fine.F, p.coarse.V, p.coarse.F, p.coarse.V);
  EXPECT_LT((same - p.fine.V).cwiseAbs().maxCoeff(), 1e-12);

  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const double s = 1.6;
  const Eigen::RowVector3d t(0.3, -0.2, 0.5);
  auto move = [&](const MatX3d& X) -> MatX3d { return ((s * X * R.transpose()).rowwise() + t).eval(); };
  const MatX3d moved = gg::carry_through_coarse(p.fine.V, p.fine.F, p.coarse.V, p.coarse.F, move(p.coarse.V));
  EXPECT_LT((moved - move(p.fine.V)).cwiseAbs().maxCoeff(), 1e-12 * 10);
}

TEST(CoarseStart, FaceJacobiansSolveBackToTheCarriedShape) {
  const Pair p = tshirt_and_coarse_copy();
  // A smooth non-rigid motion of the coarse mesh: a bend about z growing with height and a
  // sideways stretch.
  MatX3d D = p.coarse.V;
  for (Eigen::Index v = 0; v < D.rows(); ++v) {
    const double y = p.coarse.V(v, 1), a = 0.6 * y;
    D(v, 0) = 1.3 * (std::cos(a) * p.coarse.V(v, 0) - std::sin(a) * y);
    D(v, 1) = std::sin(a) * p.coarse.V(v, 0) + std::cos(a) * y;
  }
  const MatX3d X = gg::carry_through_coarse(p.fine.V, p.fine.F, p.coarse.V, p.coarse.F, D);
  // The carried shape moved (this is not the identity) but kept its triangles (no folds).
  EXPECT_GT((X - p.fine.V).rowwise().norm().maxCoeff(), 0.05);
  EXPECT_GT(gg::triangle_min_angles(X, p.fine.F).minCoeff(), 1.0);

  const gg::JacobianDeformer deformer(p.fine.V, p.fine.F);
  const Eigen::MatrixXd J = gg::face_jacobians(p.fine.V, X, p.fine.F);
  ASSERT_EQ(J.rows(), 3 * p.fine.F.rows());
  const MatX3d S = deformer.solve(J, Eigen::RowVector3d::Zero());
  const Eigen::RowVector3d shift = (X - S).colwise().mean();
  EXPECT_LT(((S.rowwise() + shift) - X).cwiseAbs().maxCoeff(), 1e-8);
  // The identity map gives the identity blocks.
  EXPECT_LT((gg::face_jacobians(p.fine.V, p.fine.V, p.fine.F) - deformer.identity_jacobians()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CoarseStart, DeformationStartsFromTheCoarseCopysFit) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh templ = gg::make_tshirt_mesh({.edge_length = 0.03});
  const gg::TriMesh guide = gg::make_dress_guide_mesh();
  gg::DeformConfig c;
  c.iterations = 150;
  c.mesh_samples = c.guide_samples = 500;
  c.views = 1;
  c.view_size = 48;
  c.coarse_view_size = 24;
  c.stop_window = 15;
  c.stop_min_iterations = 30;
  c.stop_rel_change = 0.02;
  c.stop_iou_change = 1.0;
  c.cd_decay_length = 20;
  c.coarse_mesh_faces = 400;
  c.fine_iterations = 12;
  ASSERT_GT(templ.F.rows(), 2 * c.coarse_mesh_faces);
  const gg::DeformResult r = gg::deform_to_guide(templ, guide, c);
  EXPECT_TRUE(r.coarse_mesh.skipped.empty()) << r.coarse_mesh.skipped;
  EXPECT_GT(r.coarse_mesh.faces, 200);
  EXPECT_LT(r.coarse_mesh.faces, 800);
  EXPECT_GT(r.coarse_mesh.iterations_run, 30);
  EXPECT_EQ(r.iterations_run, c.fine_iterations);
  ASSERT_FALSE(r.convergence.empty());
  EXPECT_NE(r.convergence[0].reason.find("face copy"), std::string::npos) << r.convergence[0].reason;
  EXPECT_NE(r.stop_reason.find("fine_iterations"), std::string::npos) << r.stop_reason;
  EXPECT_EQ(r.V.rows(), templ.V.rows());
  EXPECT_TRUE(r.V.allFinite());

  // The first iteration on the template already has the coarse copy's fit: its Chamfer term is
  // near the copy's last one and far below the undeformed template's.
  gg::DeformConfig none = c;
  none.coarse_mesh_faces = 0;
  none.iterations = 1;
  const double undeformed = gg::deform_to_guide(templ, guide, none).history.at(0).terms.at("cd");
  const double first = r.history.at(0).terms.at("cd");
  const double coarse_last = r.coarse_mesh.final_terms.at("cd");
  EXPECT_LT(first, 0.25 * undeformed);
  EXPECT_LT(first, 2.0 * coarse_last + 1e-4);
  // Full Chamfer weight in this stage: the weighted total holds cd at its full weight.
  EXPECT_LT(r.history.back().terms.at("cd"), 0.25 * undeformed);

  // Off for a template that is not more than twice as fine, and without the convergence stop.
  gg::DeformConfig big = c;
  big.coarse_mesh_faces = int(templ.F.rows());
  big.iterations = 3;
  EXPECT_EQ(gg::deform_to_guide(templ, guide, big).coarse_mesh.faces, 0);
  gg::DeformConfig fixed = c;
  fixed.stop_window = 0;
  fixed.iterations = 3;
  const gg::DeformResult rf = gg::deform_to_guide(templ, guide, fixed);
  EXPECT_EQ(rf.coarse_mesh.faces, 0);
  EXPECT_EQ(rf.iterations_run, 3);
}

TEST(CoarseStart, ConfigKeysAreReadAndChecked) {
  const gg::DeformConfig c = gg::deform_config_from_json({{"coarse_mesh_faces", 3000}, {"fine_iterations", 40}}, "test");
  EXPECT_EQ(c.coarse_mesh_faces, 3000);
  EXPECT_EQ(c.fine_iterations, 40);
  EXPECT_EQ(gg::to_json(c).at("fine_iterations"), 40);
  EXPECT_EQ(gg::deform_config_from_json({{"coarse_mesh_faces", 0}}, "test").coarse_mesh_faces, 0);
  EXPECT_THROW(gg::deform_config_from_json({{"coarse_mesh_faces", 50}}, "test"), gg::InvalidInputError);
  EXPECT_THROW(gg::deform_config_from_json({{"fine_iterations", 0}}, "test"), gg::InvalidInputError);
}

}  // namespace
