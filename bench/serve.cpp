// The studio's interactive cloth: one frame (1/60 s) of the simulation a "touch the cloth" session
// runs, on the built-in T-shirt (about 2.6K vertices), pinned at the top as without a body.
// Frames per second the page can receive = 1000 / wall ms per frame.
//
//   build/bin/bench_serve --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include "gg/mesh/weld.h"
#include "gg/pipeline/template_library.h"
#include "gg/serve/cloth_session.h"

static void BM_StudioClothFrame(benchmark::State& state) {
  const gg::TriMesh shirt = gg::builtin_template("tshirt");
  const gg::WeldResult w = gg::weld_positions(shirt.V, shirt.F, 1e-7);
  gg::serve::ClothSessionOptions o;
  o.substeps = int(state.range(0));
  gg::sim::ClothSolver solver(w.V, w.F, gg::serve::interactive_cloth_params(o));
  solver.set_pinned(gg::serve::top_vertices(w.V, o.pin_top_fraction));
  for (int i = 0; i < 30; ++i) solver.step(o.frame_dt);  // past the first fall
  for (auto _ : state) benchmark::DoNotOptimize(solver.step(o.frame_dt));
  state.counters["vertices"] = double(w.V.rows());
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StudioClothFrame)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
