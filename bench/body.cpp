// Body model and fitting speed: building the default parametric body (CGAL surface mesher,
// skinning weights), posing and reshaping it, and fitting it to a T-shirt.
//   build/bin/bench_body
// Counters: vertices / faces of the body; for the fit, the garment's vertices and its final
// mean distance to the body (mm) and fraction of garment vertices inside.
#include <benchmark/benchmark.h>

#include "gg/body/fit.h"
#include "gg/body/parametric_body.h"
#include "gg/body/posable_body.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/weld.h"

namespace {

void BM_BodyMake(benchmark::State& state) {
  gg::body::ParametricBody b;
  for (auto _ : state) {
    b = gg::body::make_parametric_body(gg::body::BodyShape{});
    benchmark::DoNotOptimize(b.mesh.V.data());
  }
  state.counters["vertices"] = static_cast<double>(b.mesh.V.rows());
  state.counters["faces"] = static_cast<double>(b.mesh.F.rows());
}
BENCHMARK(BM_BodyMake)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_BodyReshapeAndPose(benchmark::State& state) {
  const auto body = gg::body::load_body("default");
  Eigen::VectorXd shape = body->shape_start();
  std::vector<Eigen::Vector3d> pose(static_cast<size_t>(body->skeleton().num_joints()),
                                    Eigen::Vector3d::Zero());
  pose[1] = Eigen::Vector3d(0.1, 0, 0);
  shape *= 1.02;
  gg::MatX3d V;
  for (auto _ : state) {
    V = body->vertices(shape, pose);
    benchmark::DoNotOptimize(V.data());
  }
  state.counters["vertices"] = static_cast<double>(V.rows());
}
BENCHMARK(BM_BodyReshapeAndPose)->Unit(benchmark::kMillisecond);

void BM_FitTshirt(benchmark::State& state) {
  const auto body = gg::body::load_body("default");
  // The procedural T-shirt (0.7 m, metres) with its top at a standing adult's neck.
  const gg::TriMesh shirt = gg::make_tshirt_mesh({.edge_length = 0.0176});
  const gg::WeldResult w = gg::weld_positions(shirt.V, shirt.F);
  gg::MatX3d G = w.V;
  G.col(1).array() += 1.46 - G.col(1).maxCoeff();
  gg::body::FitResult r;
  for (auto _ : state) {
    r = gg::body::fit_body(*body, G, w.F);
    benchmark::DoNotOptimize(r.V.data());
  }
  state.counters["garment_vertices"] = static_cast<double>(G.rows());
  state.counters["mean_distance_mm"] = 1000 * r.stages.back().after.mean_distance;
  state.counters["inside_frac"] = r.stages.back().after.penetrating_fraction;
}
BENCHMARK(BM_FitTshirt)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
