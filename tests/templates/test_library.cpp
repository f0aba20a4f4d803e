#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include "gg/core/errors.h"

#include "gg/geometry/self_intersections.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"
#include "gg/sim/drape.h"
#include "gg/templates/garment_library.h"
#include "gg/templates/relax_garment.h"

namespace {
using namespace gg::templates;

double tri_area2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

// Relaxed around the body proxy: front and back a body's depth apart where the torso is (the
// chest of tops, dresses and jackets, the hips of skirts, 8 cm below the waistband of trousers
// and shorts: not the ~10 cm the seam rounding gives, nor the 7-14 cm of a relaxation that pushed
// the cloth through itself), and the legs tubes around the proxy's legs (at least half as deep
// as wide halfway between crotch and hem; a flattened leg is ~25%).
void expect_body_depth(const GarmentKind& k, const gg::TriMesh& m) {
  const Eigen::Vector3d hi = m.V.colwise().maxCoeff();
  const bool legwear = k.kind == "trousers";
  const double level = legwear ? hi.y() - 0.08 : k.kind == "skirt" ? hi.y() - 0.2 : hi.y() - 0.25;
  Eigen::AlignedBox2d torso;  // (x, z)
  for (int v = 0; v < m.V.rows(); ++v)
    if (std::abs(m.V(v, 1) - level) < 0.03 && std::abs(m.V(v, 0)) < 0.15) torso.extend(Eigen::Vector2d(m.V(v, 0), m.V(v, 2)));
  ASSERT_FALSE(torso.isEmpty());
  EXPECT_GE(torso.sizes().y(), 0.18) << "depth at y = " << level;
  EXPECT_LE(torso.sizes().y(), 0.36) << "depth at y = " << level;
  if (!legwear) return;
  double crotch = hi.y();  // the lowest point on the centre line (the legs are either side of it)
  for (int v = 0; v < m.V.rows(); ++v)
    if (std::abs(m.V(v, 0)) < 0.02) crotch = std::min(crotch, m.V(v, 1));
  for (const double side : {-1.0, 1.0}) {
    Eigen::AlignedBox2d leg;
    for (int v = 0; v < m.V.rows(); ++v)
      if (std::abs(m.V(v, 1) - 0.5 * crotch) < 0.02 && side * m.V(v, 0) > 0) leg.extend(Eigen::Vector2d(m.V(v, 0), m.V(v, 2)));
    ASSERT_FALSE(leg.isEmpty());
    EXPECT_GE(leg.sizes().y(), 0.5 * leg.sizes().x()) << "leg " << side << " at y = " << 0.5 * crotch;
  }
}

// Every property a built-in template promises (the "done when" list, less the hang).
void check_template(const GarmentKind& k, const SewnGarment& g, const std::string& what) {
  SCOPED_TRACE(what);
  const gg::TriMesh& m = g.mesh;
  const gg::TopologyReport topo = gg::analyze_topology(m.V, m.F);
  EXPECT_EQ(topo.components.count, 1);
  EXPECT_TRUE(topo.nonmanifold_edges.empty());
  EXPECT_TRUE(topo.nonmanifold_vertices.empty());
  EXPECT_TRUE(topo.is_consistently_oriented());
  EXPECT_TRUE(topo.degenerate_faces.empty());
  EXPECT_TRUE(topo.unreferenced_vertices.empty());
  EXPECT_EQ(static_cast<int>(topo.boundary_loops.size()), k.openings);
  for (const auto& loop : topo.boundary_loops) EXPECT_GT(loop.area, 1e-3) << "an opening closed";
  EXPECT_EQ(gg::count_self_intersections(m.V, m.F), 0);
  const gg::QualityReport q = gg::analyze_quality(m.V, m.F);
  EXPECT_GE(q.min_angle.p01, 25.0);
  // Folds (adjacent faces at more than 90 degrees): the band collar's ends, one or two triangles
  // wide, relax into a few creases; nowhere else.
  EXPECT_LE(q.folded_edges, k.name == "polo-shirt" ? std::max(3, q.interior_edges / 500) : 0);
  // Metres, standing on y = 0, centred on the Y axis; Y up: taller than deep.
  const Eigen::Vector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  EXPECT_NEAR(lo.y(), 0.0, 1e-9);
  EXPECT_GT(hi.y(), 0.25);
  EXPECT_LT(hi.y(), 1.6);
  EXPECT_NEAR(lo.x() + hi.x(), 0.0, 1e-9);
  EXPECT_GT(hi.y() - lo.y(), hi.z() - lo.z());
  expect_body_depth(k, m);
  // Front faces +Z: the outward normals of each panel's faces sum along its placement.
  Eigen::MatrixX3d group_normal = Eigen::MatrixX3d::Zero(static_cast<int>(m.group_names.size()), 3);
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    group_normal.row(m.face_group(f)) += (b - a).cross(c - a).transpose();
  }
  for (int p = 0; p < static_cast<int>(m.group_names.size()); ++p) {
    const std::string& n = m.group_names[p];
    const double z = group_normal.row(p).normalized().z();
    if (n.find("front") != std::string::npos) {
      EXPECT_GT(z, 0.5) << n;
    }
    if (n.find("back") != std::string::npos) {
      EXPECT_LT(z, -0.5) << n;
    }
  }
  // UVs: in [0,1]^2, counter-clockwise, one island per panel in disjoint boxes, and one texel
  // density (UV area per 3D area) for every panel.
  ASSERT_TRUE(m.has_uvs());
  EXPECT_GE(m.UV.minCoeff(), 0.0);
  EXPECT_LE(m.UV.maxCoeff(), 1.0);
  const int np = static_cast<int>(m.group_names.size());
  std::vector<Eigen::AlignedBox2d> box(np);
  std::vector<double> uv_area(np, 0), area(np, 0);
  for (int f = 0; f < m.num_faces(); ++f) {
    const int p = m.face_group(f);
    const Eigen::Vector2d a = m.UV.row(m.FUV(f, 0)), b = m.UV.row(m.FUV(f, 1)), c = m.UV.row(m.FUV(f, 2));
    const double a2 = tri_area2(a, b, c);
    EXPECT_GT(a2, 0.0);
    uv_area[p] += 0.5 * a2;
    for (const auto& u : {a, b, c}) box[p].extend(u);
    const Eigen::Vector3d x = m.V.row(m.F(f, 0)), y = m.V.row(m.F(f, 1)), z = m.V.row(m.F(f, 2));
    area[p] += 0.5 * (y - x).cross(z - x).norm();
  }
  for (int p = 0; p < np; ++p)
    for (int r = p + 1; r < np; ++r) EXPECT_FALSE(box[p].intersects(box[r])) << m.group_names[p] << " " << m.group_names[r];
  const double density = uv_area[0] / area[0];
  for (int p = 1; p < np; ++p) EXPECT_NEAR(uv_area[p] / area[p] / density, 1.0, 0.35) << m.group_names[p];
}

TEST(Library, HasTwelveGarmentsWithValidDefaults) {
  EXPECT_GE(garment_library().size(), 12u);
  for (const GarmentKind& k : garment_library()) {
    for (const GarmentParameter& p : k.parameters) {
      EXPECT_LE(p.min, p.value) << k.name << "." << p.name;
      EXPECT_LE(p.value, p.max) << k.name << "." << p.name;
    }
    EXPECT_EQ(find_garment(k.name), &k);
  }
  EXPECT_EQ(find_garment("cape"), nullptr);
}

TEST(Library, EveryTemplateAtDefaults) {
  for (const GarmentKind& k : garment_library()) check_template(k, make_garment(k, {}, 3.0), k.name);
}

// Every bar for seeded random parameters within the documented ranges (two draws per garment;
// a wider sweep, 12 draws at 2 and 3 cm, gave at least 28 degrees everywhere).
TEST(Library, RandomParametersWithinRanges) {
  std::mt19937 rng(17);
  for (const GarmentKind& k : garment_library()) {
    for (int draw = 0; draw < 2; ++draw) {
      ParameterValues v;
      for (const GarmentParameter& p : k.parameters) v[p.name] = std::uniform_real_distribution<double>(p.min, p.max)(rng);
      std::string what = k.name;
      for (const auto& [n, x] : v) what += " " + n + "=" + std::to_string(x);
      check_template(k, make_garment(k, v, 3.0), what);
    }
  }
}

// The depth bars at the default 2 cm particle distance too (the other tests use 3 cm): finer
// cloth is more easily pushed through itself by the growing proxy. Every garment at its defaults;
// seeded draws within the documented ranges for the trousers, the shorts and the polo, whose
// rest shapes stayed flat at 2 cm (a wider sweep is in docs/PERFORMANCE.md).
TEST(Library, BodyDepthAtTwoCentimetres) {
  std::mt19937 rng(23);
  for (const GarmentKind& k : garment_library()) {
    const int draws = k.kind == "trousers" || k.name == "polo-shirt" ? 2 : 1;
    for (int draw = 0; draw < draws; ++draw) {
      ParameterValues v;
      if (draw > 0)
        for (const GarmentParameter& p : k.parameters) v[p.name] = std::uniform_real_distribution<double>(p.min, p.max)(rng);
      std::string what = k.name;
      for (const auto& [n, x] : v) what += " " + n + "=" + std::to_string(x);
      SCOPED_TRACE(what);
      const gg::TriMesh m = make_garment(k, v, 2.0).mesh;
      EXPECT_EQ(gg::count_self_intersections(m.V, m.F), 0);
      expect_body_depth(k, m);
    }
  }
}

// The relaxation is what keeps the triangles: without it the rounded seams distort them (below
// 25 degrees on the long sleeves), with it the edges are within 2% of the pattern's on average.
TEST(Library, RelaxedRestShapeKeepsThePatternsEdgeLengths) {
  const GarmentKind& k = *find_garment("open-jacket");
  const ParameterValues v = {{"chest", 128}, {"sleeve_angle", 43}, {"sleeve_length", 62}};
  SewOptions o;
  o.mesh.particle_distance = 3.0;
  o.rest = k.rest;
  const SewnGarment relaxed = sew_pattern(make_pattern(k, v), o);
  o.relax.frames = 0;
  const SewnGarment rounded = sew_pattern(make_pattern(k, v), o);
  EXPECT_EQ(relaxed.mesh.F, rounded.mesh.F);
  const double strain_relaxed = pattern_strain(relaxed.mesh, relaxed.uv_scale);
  const double strain_rounded = pattern_strain(rounded.mesh, rounded.uv_scale);
  EXPECT_LE(strain_relaxed, 0.02);
  EXPECT_LT(strain_relaxed, 0.5 * strain_rounded);
  const double angle_relaxed = gg::analyze_quality(relaxed.mesh.V, relaxed.mesh.F).min_angle.p01;
  EXPECT_GE(angle_relaxed, 25.0);
  EXPECT_GT(angle_relaxed, gg::analyze_quality(rounded.mesh.V, rounded.mesh.F).min_angle.p01 + 3.0);
  EXPECT_EQ(gg::count_self_intersections(relaxed.mesh.V, relaxed.mesh.F), 0);
}

TEST(Library, ExtremeParameters) {
  for (const GarmentKind& k : garment_library()) {
    for (int corner = 0; corner < 2; ++corner) {
      ParameterValues v;
      for (const GarmentParameter& p : k.parameters) v[p.name] = corner ? p.max : p.min;
      check_template(k, make_garment(k, v, 3.0), k.name + (corner ? " at max" : " at min"));
    }
  }
}

TEST(Library, ParametersAreChecked) {
  const GarmentKind& k = *find_garment("t-shirt");
  EXPECT_THROW(resolve_parameters(k, {{"chest", 10}}), gg::UsageError);
  EXPECT_THROW(resolve_parameters(k, {{"wingspan", 100}}), gg::UsageError);
  EXPECT_DOUBLE_EQ(resolve_parameters(k, {{"chest", 110}}).at("chest"), 110);
  // Parameters change the garment: a longer sleeve makes a wider T-shirt.
  const auto a = make_garment(k, {{"sleeve_length", 12}}, 4.0).mesh, b = make_garment(k, {{"sleeve_length", 30}}, 4.0).mesh;
  EXPECT_GT(b.V.col(0).maxCoeff() - a.V.col(0).maxCoeff(), 0.1);
}

TEST(Library, ParticleDistanceSetsResolution) {
  const GarmentKind& k = *find_garment("straight-skirt");
  const auto coarse = make_garment(k, {}, 4.0).mesh, fine = make_garment(k, {}, 2.0).mesh;
  EXPECT_NEAR(double(fine.num_faces()) / coarse.num_faces(), 4.0, 1.2);
  EXPECT_THROW(make_garment(k, {}, 0.1), gg::InvalidInputError);
}

// Pinned at the top opening's rim and left to hang in the cloth simulator, every template stays
// close to its rest lengths (the rest shape is a real garment shape, not a stretched one).
TEST(Library, HangsStablyPinnedAtTheTop) {
  for (const GarmentKind& k : garment_library()) {
    const gg::TriMesh m = make_garment(k, {}, 4.0).mesh;
    gg::sim::DrapeOptions o;
    o.frames = 24;
    o.cloth.self_collision = false;
    const auto pins = gg::sim::pin_group(m.V, m.F, "top-rim");
    const auto r = gg::sim::drape(m.V, m.F, {}, {}, pins, o);
    ASSERT_TRUE(r.positions.allFinite()) << k.name;
    EXPECT_LE(r.stats.back().mean_strain, 0.02) << k.name;
    EXPECT_LT(r.stats.back().kinetic_energy, r.stats.front().kinetic_energy + 1.0) << k.name;
  }
}

}  // namespace
