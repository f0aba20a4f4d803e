// Texture stage benchmark: a 1024^2 atlas from one image on a ~40K-face procedural T-shirt.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "gg/mesh/garment_shapes.h"
#include "gg/texture/estimate_texture.h"
#include "gg/texture/texel_geometry.h"

namespace {

struct Scene {
  gg::TriMesh mesh;
  cv::Mat image, mask;
  gg::PixelFromXy A;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    sc.mesh = gg::make_tshirt_mesh({.edge_length = 0.0066});
    const Eigen::Vector3d lo = sc.mesh.V.colwise().minCoeff(), hi = sc.mesh.V.colwise().maxCoeff();
    const int W = 768, H = 768;
    const double scale = 0.9 * std::min(W / (hi.x() - lo.x()), H / (hi.y() - lo.y()));
    const Eigen::Vector3d c = 0.5 * (lo + hi);
    sc.A = gg::make_pixel_from_xy(scale, 0.5 * W - scale * c.x(), 0.5 * H + scale * c.y());
    sc.image = cv::Mat(H, W, CV_8UC3);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        sc.image.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x / 3), uchar(y / 3), uchar(((x / 32 + y / 32) % 2) * 200));
    sc.mask = cv::Mat(H, W, CV_8U, cv::Scalar(255));
    return sc;
  }();
  return s;
}

void BM_TextureTexelGeometry1024(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(gg::compute_texel_geometry(s.mesh, 1024));
  state.counters["faces"] = double(s.mesh.num_faces());
}

// Front + mirrored back, harmonic fill, padding (no view selection).
void BM_TextureFrontBack1024(benchmark::State& state) {
  const Scene& s = scene();
  gg::TextureOptions o;
  o.view_selection = false;
  for (auto _ : state) benchmark::DoNotOptimize(gg::estimate_texture(s.mesh, s.image, s.mask, s.A, {}, o));
  state.counters["faces"] = double(s.mesh.num_faces());
}

// The default stage: front + mirrored back + up to 6 views painted by the classical painter.
void BM_TextureDefault1024(benchmark::State& state) {
  const Scene& s = scene();
  gg::TextureResult r;
  for (auto _ : state) r = gg::estimate_texture(s.mesh, s.image, s.mask, s.A, {}, {});
  state.counters["faces"] = double(s.mesh.num_faces());
  state.counters["views"] = double(r.report["views"].size());
  state.counters["harmonic_fraction"] = r.report["harmonic_fill_fraction"].get<double>();
}

}  // namespace

BENCHMARK(BM_TextureTexelGeometry1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TextureFrontBack1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TextureDefault1024)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();
