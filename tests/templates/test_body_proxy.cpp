// The body proxy of the rest-shape relaxation: its limbs' exact distance, its torso sized from the
// garment's measurements, and the sampled distance grid the cloth solver collides with.
#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <vector>

#include "gg/core/errors.h"
#include "gg/sim/cloth.h"
#include "gg/templates/body_proxy.h"
#include "gg/templates/garment_library.h"

namespace {
using namespace gg::templates;

// Distance to the round cone by brute force: the smallest |p - c(t)| - r(t) over balls along the
// axis with linearly varying radius (their union is the hull; outside it this is the distance,
// inside it differs by the cosine of the taper, here under 0.1%).
double brute_round_cone(const Eigen::Vector3d& p, const ProxyLimb& l) {
  double best = 1e300;
  for (int i = 0; i <= 20000; ++i) {
    const double t = i / 20000.0;
    const Eigen::Vector3d c = (1 - t) * l.a + t * l.b;
    best = std::min(best, (p - c).norm() - ((1 - t) * l.ra + t * l.rb));
  }
  return best;
}

TEST(BodyProxy, LimbIsTheExactDistanceToARoundCone) {
  BodyProxy proxy;
  proxy.top_y = -1e3;  // no torso: the limb alone
  const ProxyLimb limb{Eigen::Vector3d(10, 50, 0), Eigen::Vector3d(40, 20, 5), 5.0, 3.0};
  proxy.limbs = {limb};
  const BodyProxyField field(proxy);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 60);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.3 * u(rng));  // cm
    const double brute = std::min(brute_round_cone(p, limb), (p.y() - proxy.top_y) * 3.0);
    if (std::abs(brute) < 10) {
      EXPECT_NEAR(field(p / 100.0) * 100.0, brute, 0.05) << p.transpose();
    }
  }
}

TEST(BodyProxy, TorsoIsSizedFromTheGarment) {
  // A T-shirt's proxy at two chest sizes: the proxy's girth (its section at the chest, from the
  // field's zero crossings along x and z as an ellipse) follows the garment's chest, less ease.
  const GarmentKind& k = *find_garment("t-shirt");
  std::vector<double> girths;
  for (const double chest : {90.0, 120.0}) {
    const BodyProxy proxy = k.proxy(resolve_parameters(k, {{"chest", chest}}));
    const BodyProxyField field(proxy);
    const double y = (resolve_parameters(k, {}).at("length") - 20) / 100.0;  // about the chest
    const auto crossing = [&](const Eigen::Vector3d& dir) {
      double lo = 0, hi = 0.5;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (field(Eigen::Vector3d(0, y, 0) + mid * dir) < 0 ? lo : hi) = mid;
      }
      return lo;
    };
    EXPECT_LT(field(Eigen::Vector3d(0, y, 0)), -0.05);
    const double a = crossing(Eigen::Vector3d::UnitX()), bp = crossing(Eigen::Vector3d::UnitZ()),
                 bm = crossing(-Eigen::Vector3d::UnitZ());
    const double b = 0.5 * (bp + bm);
    const double girth = std::numbers::pi * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));  // Ramanujan
    // The plain ellipse sections (no girth calibration) run a few cm small.
    EXPECT_NEAR(girth, chest / 100.0 - 0.06, 0.06) << chest << " " << a << " " << b;
    EXPECT_LT(girth, chest / 100.0) << "the garment fits around it";
    EXPECT_GT(2 * b, 0.18) << "a body's depth";
    girths.push_back(girth);
  }
  EXPECT_NEAR(girths[1] - girths[0], 0.30, 0.04);
}

TEST(BodyProxy, SampledGridMatchesTheFieldAndCollides) {
  const GarmentKind& k = *find_garment("straight-skirt");
  const BodyProxy proxy = k.proxy(resolve_parameters(k, {}));
  const BodyProxyField field(proxy);
  const Eigen::Vector3d lo(-0.4, 0.0, -0.25), hi(0.4, 0.7, 0.25);
  const gg::sim::BodySdf sdf = body_proxy_sdf(proxy, lo, hi, 0.01);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    EXPECT_NEAR(sdf.distance(p), field(p), 0.01) << p.transpose();  // trilinear over 1 cm cells
  }
  // A particle dropped into the proxy from above the hips in the cloth solver ends outside it.
  Eigen::MatrixX3d V(3, 3);
  V << 0.0, 0.45, 0.0, 0.01, 0.45, 0.0, 0.0, 0.45, 0.01;
  Eigen::MatrixX3i F(1, 3);
  F << 0, 1, 2;
  gg::sim::ClothParams params;
  params.self_collision = false;
  gg::sim::ClothSolver solver(V, F, params);
  solver.set_body_sdf(body_proxy_sdf(proxy, lo, hi, 0.01));
  EXPECT_LT(solver.body_distance(V.row(0).transpose()), 0.0);  // starts inside
  for (int f = 0; f < 6; ++f) solver.step(1.0 / 24);
  for (int v = 0; v < 3; ++v) EXPECT_GT(field(solver.positions().row(v).transpose()), -0.002);
  EXPECT_THROW(gg::sim::BodySdf::from_field([](const Eigen::Vector3d&) { return 0.0; }, hi, lo), gg::InvalidInputError);
}

}  // namespace
