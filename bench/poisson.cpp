// Timings of the Jacobian deformer's Poisson system: construction (operators + factorisation),
// one solve (3 right-hand sides) and one backward, for each factorisation backend.
//   build/bin/bench_poisson --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// Meshes: 0 = icosphere level 5 (10,242 vertices), 1 = 141×141-cell grid (20,164 vertices),
//         2 = icosphere level 6 (40,962 vertices).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <utility>

#include "gg/core/rng.h"
#include "gg/deform/jacobian_deformer.h"
#include "gg/mesh/primitives.h"

namespace {

using gg::JacobianDeformer;
using gg::PoissonBackend;

const gg::TriMesh& mesh(int which) {
  static std::map<int, gg::TriMesh> cache;
  auto it = cache.find(which);
  if (it == cache.end()) {
    gg::TriMesh m = which == 0   ? gg::make_icosphere(1.0, 5)
                    : which == 1 ? gg::make_grid(1.0, 1.0, 141, 141)
                                 : gg::make_icosphere(1.0, 6);
    it = cache.emplace(which, std::move(m)).first;
  }
  return it->second;
}

const JacobianDeformer& deformer(int which, PoissonBackend b) {
  static std::map<std::pair<int, int>, std::unique_ptr<JacobianDeformer>> cache;
  auto& d = cache[{which, static_cast<int>(b)}];
  if (!d) d = std::make_unique<JacobianDeformer>(mesh(which).V, mesh(which).F, gg::JacobianDeformerOptions{b});
  return *d;
}

PoissonBackend backend(int64_t i) { return static_cast<PoissonBackend>(i); }

void label(benchmark::State& state, const JacobianDeformer& d) {
  state.SetLabel(std::to_string(d.num_vertices()) + "v " + d.solver_name() +
                 (d.backend() == PoissonBackend::kCholmodSupernodal   ? "_supernodal"
                  : d.backend() == PoissonBackend::kCholmodSimplicial ? "_simplicial"
                                                                       : ""));
}

void BM_Construct(benchmark::State& state) {
  const gg::TriMesh& m = mesh(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    JacobianDeformer d(m.V, m.F, {backend(state.range(1))});
    benchmark::DoNotOptimize(&d);
    state.PauseTiming();
    label(state, d);
    state.ResumeTiming();
  }
}

void BM_Solve(benchmark::State& state) {
  const JacobianDeformer& d = deformer(static_cast<int>(state.range(0)), backend(state.range(1)));
  gg::Rng rng(1);
  Eigen::MatrixXd J = d.identity_jacobians();
  for (Eigen::Index i = 0; i < J.size(); ++i) J.data()[i] += 0.1 * rng.normal();
  for (auto _ : state) {
    gg::MatX3d V = d.solve(J, Eigen::RowVector3d::Zero());
    benchmark::DoNotOptimize(V.data());
  }
  label(state, d);
}

void BM_Backward(benchmark::State& state) {
  const JacobianDeformer& d = deformer(static_cast<int>(state.range(0)), backend(state.range(1)));
  gg::Rng rng(2);
  gg::MatX3d g(d.num_vertices(), 3);
  for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = rng.normal();
  Eigen::RowVector3d dt;
  for (auto _ : state) {
    Eigen::MatrixXd dJ = d.backward(g, &dt);
    benchmark::DoNotOptimize(dJ.data());
  }
  label(state, d);
}

// Args: {mesh, backend}; backends 1 = CHOLMOD supernodal, 2 = CHOLMOD simplicial, 3 = Eigen LDLT.
void args(benchmark::internal::Benchmark* b) {
  for (int m : {0, 1, 2})
    for (int be : {1, 2, 3}) b->Args({m, be});
}

}  // namespace

BENCHMARK(BM_Construct)->Apply(args)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Solve)->Apply(args)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Backward)->Apply(args)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
