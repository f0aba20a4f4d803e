// The studio's interactive cloth: one frame (1/60 s) of the simulation a "touch the cloth" session
// runs, on the built-in T-shirt (about 2.6K vertices), pinned at the top as without a body, and
// resting on a body (an ellipsoid under its shoulders; the collision cost per vertex is a grid
// look-up, whatever the body), with the session's settings (one thread, 4 stretch passes, 2 limit
// rounds) and, for comparison, on all threads and with the drape's 8 and 5.
// Frames per second the page can receive = 1000 / wall ms per frame.
//
//   build/bin/bench_serve --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include "gg/core/parallel.h"
#include "gg/mesh/primitives.h"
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

// Arg 0: the session's settings; 1: the drape's iterations on all threads; 2: the session's
// iterations on all threads.
static void BM_StudioClothFrameOnBody(benchmark::State& state) {
  const gg::TriMesh shirt = gg::builtin_template("tshirt");
  const gg::WeldResult w = gg::weld_positions(shirt.V, shirt.F, 1e-7);
  const Eigen::RowVector3d lo = w.V.colwise().minCoeff(), hi = w.V.colwise().maxCoeff();
  gg::TriMesh body = gg::make_icosphere(1.0, 3);
  const Eigen::RowVector3d radii(0.3, 0.1, 0.375 * (hi.z() - lo.z()));
  const Eigen::RowVector3d centre(0.5 * (lo.x() + hi.x()), hi.y() - 0.12, 0.5 * (lo.z() + hi.z()));
  for (Eigen::Index v = 0; v < body.V.rows(); ++v) body.V.row(v) = body.V.row(v).cwiseProduct(radii) + centre;
  gg::serve::ClothSessionOptions o;
  if (state.range(0) == 1) {
    o.stretch_iterations = 8;
    o.limit_iterations = 5;
  }
  if (state.range(0) >= 1) o.threads = gg::num_threads();
  gg::sim::ClothSolver solver(w.V, w.F, gg::serve::interactive_cloth_params(o));
  solver.set_body(body.V, body.F);
  gg::run_with_threads(o.threads, [&] {
    for (int i = 0; i < 30; ++i) solver.step(o.frame_dt);  // settled on the body
    for (auto _ : state) benchmark::DoNotOptimize(solver.step(o.frame_dt));
  });
  state.counters["vertices"] = double(w.V.rows());
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StudioClothFrameOnBody)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
