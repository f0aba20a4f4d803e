// Coarse to fine and sample reuse: the 2D term's coarse bank, the Chamfer term's guide samples
// drawn once, and a deformation that switches from coarse to full-size views when it converges.
#include <gtest/gtest.h>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/deform/deform.h"
#include "gg/deform/deform_config.h"
#include "gg/deform/losses/chamfer_term.h"
#include "gg/deform/losses/render_terms.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"
#include "gg/render/render_loss_2d.h"

namespace {

using gg::MatX3d;

const Eigen::MatrixXd no_jacobians;  // the terms here are position terms

std::vector<gg::TargetView> bank_of(const gg::TriMesh& m, const std::vector<gg::Camera>& cams, int size) {
  std::vector<gg::TargetView> bank;
  gg::MeshRenderer r(m.F);
  for (gg::Camera c : cams) {
    c.width = c.height = size;
    bank.push_back(r.render(m.V, c));
  }
  return bank;
}

// Six random cameras around the guide, the same every call.
std::vector<gg::Camera> six_cameras(const gg::TriMesh& guide) {
  gg::Rng cam_rng(3);
  gg::RenderLossOptions bank_options;
  bank_options.views = 6;
  return gg::RenderLoss2D(guide.F, bank_options).sample_views(cam_rng);
}

TEST(CoarseToFine, RenderTermUsesTheCoarseBankUntilSwitched) {
  const gg::TriMesh guide = gg::make_icosphere(0.9, 3);
  const gg::TriMesh mesh = gg::make_icosphere(0.7, 2);
  gg::RenderLossOptions o;
  o.views = 2;
  const std::vector<gg::Camera> cams = six_cameras(guide);
  const auto fine = bank_of(guide, cams, 64), coarse = bank_of(guide, cams, 32);

  gg::MultiViewRenderTerm term(mesh.F, o, fine, coarse);
  EXPECT_TRUE(term.coarse());
  gg::Rng rng(11);
  gg::LossLog log;
  const gg::LossState st{mesh.V, no_jacobians, 0, &rng, nullptr};
  MatX3d g;
  const double e_coarse = term.value_and_gradient(st, &g, log);

  // The same draws against the coarse targets directly.
  gg::Rng rng2(11);
  std::vector<gg::TargetView> drawn;
  for (int k = 0; k < o.views; ++k) drawn.push_back(coarse[std::size_t(rng2.next() % coarse.size())]);
  gg::RenderLoss2D direct(mesh.F, o);
  EXPECT_DOUBLE_EQ(e_coarse, direct.value_and_grad(mesh.V, drawn, nullptr));
  EXPECT_EQ(drawn.front().camera.width, 32);

  term.use_coarse(false);
  gg::Rng rng3(11);
  const gg::LossState st3{mesh.V, no_jacobians, 0, &rng3, nullptr};
  std::vector<gg::TargetView> drawn_fine;
  gg::Rng rng4(11);
  for (int k = 0; k < o.views; ++k) drawn_fine.push_back(fine[std::size_t(rng4.next() % fine.size())]);
  EXPECT_DOUBLE_EQ(term.value_and_gradient(st3, nullptr, log), direct.value_and_grad(mesh.V, drawn_fine, nullptr));

  gg::MultiViewRenderTerm plain(mesh.F, o, fine);
  EXPECT_FALSE(plain.coarse());
  EXPECT_THROW(plain.use_coarse(true), gg::InvalidInputError);
  std::vector<gg::TargetView> short_bank(coarse.begin(), coarse.begin() + 2);
  EXPECT_THROW(gg::MultiViewRenderTerm(mesh.F, o, fine, short_bank), gg::InvalidInputError);
}

TEST(CoarseToFine, GuideSamplesDrawnOnceAndMeshSamplesHeld) {
  const gg::TriMesh guide = gg::make_icosphere(1.1, 3);
  const gg::TriMesh mesh = gg::make_icosphere(0.8, 2);
  auto eval = [&](gg::ChamferTerm& t, gg::Rng& rng) {
    gg::LossLog log;
    const gg::LossState st{mesh.V, no_jacobians, 0, &rng, nullptr};
    return t.value_and_gradient(st, nullptr, log);
  };
  // Samples held (guide once, mesh every 3): the same V gives the same value while they are held.
  gg::ChamferTermOptions ho;
  ho.mesh_samples = ho.guide_samples = 300;
  ho.guide_resample_every = 0;
  ho.mesh_resample_every = 3;
  gg::ChamferTerm held(guide.V, guide.F, mesh.F, ho);
  gg::Rng rng(4);
  const double a = eval(held, rng), b = eval(held, rng), c = eval(held, rng);
  EXPECT_EQ(a, b);
  EXPECT_EQ(b, c);
  const double d = eval(held, rng);  // fresh mesh samples
  EXPECT_NE(c, d);
  // Resampled every evaluation (the default): the value changes every time.
  gg::ChamferTermOptions fo;
  fo.mesh_samples = fo.guide_samples = 300;
  gg::ChamferTerm fresh(guide.V, guide.F, mesh.F, fo);
  gg::Rng rng2(4);
  EXPECT_NE(eval(fresh, rng2), eval(fresh, rng2));
  gg::ChamferTermOptions bad = fo;
  bad.mesh_resample_every = 0;
  EXPECT_THROW(gg::ChamferTerm(guide.V, guide.F, mesh.F, bad), gg::InvalidInputError);
  bad = fo;
  bad.guide_resample_every = -1;
  EXPECT_THROW(gg::ChamferTerm(guide.V, guide.F, mesh.F, bad), gg::InvalidInputError);
}

TEST(CoarseToFine, CoarseViewCountIsDrawnWhileCoarse) {
  const gg::TriMesh guide = gg::make_icosphere(0.9, 3);
  const gg::TriMesh mesh = gg::make_icosphere(0.7, 2);
  gg::RenderLossOptions o;
  o.views = 3;
  const std::vector<gg::Camera> cams = six_cameras(guide);
  const auto fine = bank_of(guide, cams, 48), coarse = bank_of(guide, cams, 24);
  gg::MultiViewRenderTerm term(mesh.F, o, fine, coarse);
  term.set_coarse_views(1);
  gg::LossLog log;
  gg::Rng rng(5);
  const gg::LossState st{mesh.V, no_jacobians, 0, &rng, nullptr};
  const double e = term.value_and_gradient(st, nullptr, log);
  // One draw from the stream, against the coarse bank.
  gg::Rng rng2(5);
  const gg::TargetView& one = coarse[std::size_t(rng2.next() % coarse.size())];
  gg::RenderLoss2D direct(mesh.F, o);
  EXPECT_DOUBLE_EQ(e, direct.value_and_grad(mesh.V, {one}, nullptr));
  EXPECT_EQ(rng.next(), rng2.next());  // the term drew exactly one view
  // Full size: o.views draws again.
  term.use_coarse(false);
  gg::Rng rng3(5), rng4(5);
  const gg::LossState st3{mesh.V, no_jacobians, 0, &rng3, nullptr};
  term.value_and_gradient(st3, nullptr, log);
  for (int k = 0; k < o.views; ++k) rng4.next();
  EXPECT_EQ(rng3.next(), rng4.next());
  EXPECT_THROW(term.set_coarse_views(-1), gg::InvalidInputError);
}

TEST(CoarseToFine, CoarseChamferSamplesUseASubsetOfTheGuideUntilSwitched) {
  const gg::TriMesh guide = gg::make_icosphere(1.1, 3);
  const gg::TriMesh mesh = gg::make_icosphere(0.8, 2);
  auto eval = [&](gg::ChamferTerm& t, gg::Rng& rng, gg::LossLog& log) {
    const gg::LossState st{mesh.V, no_jacobians, 0, &rng, nullptr};
    return t.value_and_gradient(st, nullptr, log);
  };
  gg::ChamferTermOptions co;
  co.mesh_samples = co.guide_samples = 400;
  co.guide_resample_every = 0;
  co.coarse_mesh_samples = co.coarse_guide_samples = 50;
  gg::ChamferTerm term(guide.V, guide.F, mesh.F, co);
  EXPECT_TRUE(term.coarse());
  // The same stream with full counts: a different value (other sample counts) until switched,
  // then the full term's draws differ only by the mesh samples drawn meanwhile.
  gg::Rng rng(9);
  gg::LossLog log;
  const double coarse_value = eval(term, rng, log);
  gg::ChamferTermOptions fo = co;
  fo.coarse_mesh_samples = fo.coarse_guide_samples = 0;
  gg::ChamferTerm full(guide.V, guide.F, mesh.F, fo);
  EXPECT_FALSE(full.coarse());
  gg::Rng rng2(9);
  gg::LossLog log2;
  const double full_value = eval(full, rng2, log2);
  EXPECT_NE(coarse_value, full_value);
  // Both share the guide draw (the coarse term uses its first 50 samples): after switching, the
  // coarse term evaluates the full guide, so with the same mesh samples the two agree.
  term.use_coarse(false);
  gg::Rng a(21), b(21);
  EXPECT_DOUBLE_EQ(eval(term, a, log), eval(full, b, log2));
  gg::ChamferTermOptions bad = co;
  bad.coarse_mesh_samples = -1;
  EXPECT_THROW(gg::ChamferTerm(guide.V, guide.F, mesh.F, bad), gg::InvalidInputError);
}

TEST(CoarseToFine, DeformationSwitchesToFullSizeViewsWhenItConverges) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh templ = gg::make_tshirt_mesh({.edge_length = 0.06});
  const gg::TriMesh guide = gg::make_dress_guide_mesh();
  gg::DeformConfig c;
  c.iterations = 400;
  c.mesh_samples = c.guide_samples = 400;
  c.views = 1;
  c.view_size = 48;
  c.coarse_view_size = 24;
  c.guide_resample_every = 0;
  c.stop_window = 15;
  c.stop_min_iterations = 30;
  c.stop_rel_change = 0.02;
  c.stop_iou_change = 1.0;
  c.cd_decay_length = 20;
  const gg::DeformResult r = gg::deform_to_guide(templ, guide, c);
  ASSERT_FALSE(r.convergence.empty()) << r.stop_reason;
  EXPECT_NE(r.convergence[0].reason.find("full Chamfer weight"), std::string::npos) << r.convergence[0].reason;
  EXPECT_TRUE(r.V.allFinite());
  // The 2D loss is averaged over pixels, so the coarse and full-size values are of one scale:
  // no jump by the pixel ratio (4x) at the switch.
  const int s = r.convergence[0].iteration;
  ASSERT_GT(int(r.history.size()), s + 5);
  const double before = r.history[std::size_t(s - 1)].terms.at("2d");
  const double after = r.history[std::size_t(s + 1)].terms.at("2d");
  EXPECT_LT(after, 3.0 * before);
  EXPECT_GT(after, before / 3.0);
  // The polish after the last iteration (default polish_min_angle 30) never lowers the smallest
  // angle, and the result carries what it reports (angles survive the similarity to the guide).
  EXPECT_GE(r.polish.min_angle_after, r.polish.min_angle_before);
  EXPECT_NEAR(gg::triangle_min_angles(r.V, templ.F).minCoeff(), r.polish.min_angle_after, 1e-6);
}

}  // namespace

TEST(CoarseToFine, GuideSamplesByTemplateSizeFollowTheVertexCount) {
  // guide_resample_every = -1: fresh guide samples every iteration for a template with more
  // vertices than guide samples, one fixed set otherwise.
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh templ = gg::make_tshirt_mesh({.edge_length = 0.06});
  const gg::TriMesh guide = gg::make_dress_guide_mesh();
  auto run = [&](int guide_samples, int every) {
    gg::DeformConfig c;
    c.iterations = 12;
    c.mesh_samples = 300;
    c.guide_samples = guide_samples;
    c.guide_resample_every = every;
    c.views = 1;
    c.view_size = 32;
    c.stop_window = 0;
    return gg::deform_to_guide(templ, guide, c).V;
  };
  const int few = int(templ.V.rows()) / 2, many = int(templ.V.rows()) * 2;
  EXPECT_EQ(run(few, -1), run(few, 1));
  EXPECT_NE(run(few, -1), run(few, 0));
  EXPECT_EQ(run(many, -1), run(many, 0));
  EXPECT_NE(run(many, -1), run(many, 1));
  EXPECT_EQ(gg::deform_config_from_json({{"guide_resample_every", -1}}, "test").guide_resample_every, -1);
  EXPECT_THROW(gg::deform_config_from_json({{"guide_resample_every", -2}}, "test"), gg::InvalidInputError);
}
