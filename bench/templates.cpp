// Template library speed: sewing a library garment at the default 2 cm particle distance (panel
// meshing, stitching, seam rounding, UVs and the relaxation around its body proxy in the cloth
// simulator), with and without the proxy, and ranking the library for a picture (--template auto).
//   build/bin/bench_templates
// BM_MakeGarment/<garment index>/<1: around the body proxy, 0: plain relaxation>; counters: the
// garment's vertices and its depth (m, front to back, a quarter of its height below the top).
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "gg/pipeline/template_library.h"
#include "gg/templates/garment_library.h"

namespace {

void BM_MakeGarment(benchmark::State& state) {
  const auto& kind = gg::templates::garment_library().at(static_cast<std::size_t>(state.range(0)));
  gg::templates::SewOptions o;
  o.mesh.particle_distance = 2.0;
  o.rest = kind.rest;
  const gg::templates::ParameterValues v = gg::templates::resolve_parameters(kind, {});
  if (state.range(1) && kind.proxy) o.relax.body = kind.proxy(v);
  gg::templates::SewnGarment g;
  for (auto _ : state) {
    g = gg::templates::sew_pattern(kind.make(v), o);
    benchmark::DoNotOptimize(g.mesh.V.data());
  }
  const auto& V = g.mesh.V;
  const double level = V.col(1).maxCoeff() - 0.25 * (V.col(1).maxCoeff() - V.col(1).minCoeff());
  double lo = 1e9, hi = -1e9;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (std::abs(V(i, 1) - level) < 0.03 && std::abs(V(i, 0)) < 0.15) lo = std::min(lo, V(i, 2)), hi = std::max(hi, V(i, 2));
  state.SetLabel(kind.name);
  state.counters["vertices"] = static_cast<double>(V.rows());
  state.counters["depth_m"] = hi - lo;
}
BENCHMARK(BM_MakeGarment)->ArgsProduct({benchmark::CreateDenseRange(0, 11, 1), {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(1);

// A symmetric garment silhouette, 320 px square: `half` is its right half from the centre top to
// the centre bottom, mirrored about x = 160.
cv::Mat mirrored_mask(const std::vector<cv::Point>& half) {
  cv::Mat mask = cv::Mat::zeros(320, 320, CV_8U);
  std::vector<cv::Point> poly;
  for (const auto& p : half) poly.emplace_back(160 + p.x, p.y + 10);
  for (auto it = half.rbegin() + 1; it + 1 != half.rend(); ++it) poly.emplace_back(160 - it->x, it->y + 10);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  return mask;
}

void rank(benchmark::State& state, const cv::Mat& mask) {
  std::vector<gg::TemplateMatch> r;
  for (auto _ : state) r = gg::rank_library_templates(mask);
  state.SetLabel(r.front().name);
}

void BM_RankTemplates(benchmark::State& state) {
  // A T-shirt's silhouette, 320 px tall.
  rank(state, mirrored_mask({{0, 10}, {30, 0}, {70, 10}, {140, 60}, {115, 105}, {85, 80}, {88, 300}, {0, 300}}));
}
BENCHMARK(BM_RankTemplates)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_RankTemplatesLongSleeves(benchmark::State& state) {
  // A long-sleeve shirt with its arms hanging steeply, 320 px tall: the sleeved garments are also
  // compared with their sleeves swung down.
  rank(state, mirrored_mask({{0, 10}, {30, 0}, {70, 10}, {100, 80}, {125, 250}, {100, 258}, {82, 110}, {82, 300}, {0, 300}}));
}
BENCHMARK(BM_RankTemplatesLongSleeves)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
