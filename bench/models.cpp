// CPU cost of the image-embedding term (gg/models, built with LibTorch) per evaluation, with the
// small test encoder (tests/models/tiny_models.h: two strided convolutions + linear, 224^2 input):
// K views of a 5.5K-face T-shirt rendered at 256^2, resized, embedded, cosine distance, and the
// backward through the encoder and the rasterizer.
//   build/bin/bench_models
// Benchmarks: EmbedTerm/K/grad (grad 0: value only, 1: value and gradient), EncoderOnly/K
// (forward + backward of K 256^2 images, no rendering). Counter load1: the 1-minute load average.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <unistd.h>

#include "gg/core/rng.h"
#include "gg/geometry/align.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/models/cosine_distance.h"
#include "gg/models/embedding_term.h"
#include "models/tiny_models.h"

namespace {

std::shared_ptr<gg::ImageEncoder> encoder() {
  static std::shared_ptr<gg::ImageEncoder> e = [] {
    const auto p = std::filesystem::temp_directory_path() / ("gg_bench_enc_" + std::to_string(getpid()) + ".pt");
    gg::test::write_tiny_encoder(p, 64);
    auto enc = std::make_shared<gg::ImageEncoder>(p);
    std::filesystem::remove(p);
    return enc;
  }();
  return e;
}

struct Scene {
  gg::MatX3d V, G;
  gg::MatX3i F, GF;
};

const Scene& scene() {
  static const Scene s = [] {
    const gg::TriMesh t = gg::make_tshirt_mesh({.edge_length = 0.0182});  // 5508 faces
    const gg::TriMesh g = gg::make_dress_guide_mesh();
    return Scene{gg::unit_box_frame(t.V).to_frame(t.V), gg::unit_box_frame(g.V).to_frame(g.V), t.F, g.F};
  }();
  return s;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double l = -1.0;
  in >> l;
  return l;
}

void BM_EmbedTerm(benchmark::State& state) {
  const Scene& s = scene();
  gg::EmbeddingTermOptions o;
  o.views = int(state.range(0));
  o.size = 256;
  gg::EmbeddingTerm term(encoder(), s.F, s.G, s.GF, o);
  std::vector<int> views;
  for (int k = 0; k < o.views; ++k) views.push_back(k);
  const bool grad = state.range(1) != 0;
  gg::MatX3d g;
  for (auto _ : state) benchmark::DoNotOptimize(term.loss(s.V, views, grad ? &g : nullptr));
  state.counters["load1"] = load_average();
}
BENCHMARK(BM_EmbedTerm)->Args({4, 0})->Args({4, 1})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncoderOnly(benchmark::State& state) {
  auto enc = encoder();
  std::vector<gg::RenderImage> images(std::size_t(state.range(0)),
                                      gg::RenderImage{256, 256, 3, std::vector<double>(256 * 256 * 3, 0.5)});
  const Eigen::MatrixXd T = Eigen::MatrixXd::Ones(state.range(0), enc->dimension());
  for (auto _ : state) {
    const Eigen::MatrixXd E = enc->forward(images, true);
    Eigen::MatrixXd dE;
    gg::cosine_distance_loss(E, T, &dE);
    benchmark::DoNotOptimize(enc->backward(dE));
  }
  state.counters["load1"] = load_average();
}
BENCHMARK(BM_EncoderOnly)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
