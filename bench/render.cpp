// Differentiable rasterizer budgets (DESIGN.md): rasterize + shading + antialias forward and
// backward at 512^2 for 20K and 82K triangles, and the full 2D supervision loss (K = 4 views at
// 256^2) on a ~5K-face mesh. Run with the default thread count (2 on the reference machine).
#include <benchmark/benchmark.h>

#include <vector>

#include "gg/core/rng.h"
#include "gg/mesh/primitives.h"
#include "gg/render/mesh_renderer.h"
#include "gg/render/render_loss_2d.h"

namespace {

void BM_RenderForwardBackward(benchmark::State& state) {
  const gg::TriMesh s = gg::make_icosphere(0.9, int(state.range(0)));
  const int size = int(state.range(1));
  const gg::Camera cam =
      gg::make_perspective_camera({0.5, 0.6, 3.2}, {0, 0, 0}, {0, 1, 0}, 40.0, size, size);
  gg::MeshRenderer r(s.F);
  std::vector<double> w(2 * std::size_t(size) * size, 1.0);
  gg::MatX3d g(s.V.rows(), 3);
  for (auto _ : state) {
    const auto& img = r.forward(s.V, cam);
    benchmark::DoNotOptimize(img.data());
    g.setZero();
    r.backward(s.V, w, &g);
    benchmark::DoNotOptimize(g.data());
  }
  state.counters["faces"] = double(s.F.rows());
}
BENCHMARK(BM_RenderForwardBackward)
    ->Args({5, 512})
    ->Args({6, 512})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

void BM_RenderLoss2D(benchmark::State& state) {
  const gg::TriMesh m = gg::make_icosphere(0.9, 4);  // 5120 faces
  gg::TriMesh guide = gg::make_icosphere(0.8, 4);
  guide.V.col(1) *= 1.2;
  gg::RenderLossOptions o;
  o.views = 4;
  o.size = 256;
  gg::RenderLoss2D loss(m.F, o);
  gg::Rng rng(1);
  std::vector<gg::TargetView> targets;
  for (const gg::Camera& c : loss.sample_views(rng))
    targets.push_back(gg::render_target_view(guide.V, guide.F, c));
  gg::MatX3d g;
  for (auto _ : state) benchmark::DoNotOptimize(loss.value_and_grad(m.V, targets, &g));
  state.counters["faces"] = double(m.F.rows());
}
BENCHMARK(BM_RenderLoss2D)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
