#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/mesh/tri_mesh.h"
#include "gg/texture/pack_uv_islands.h"

namespace {

// Appends a flat panel of nx by ny quads, w by h in 3D (in the plane z = z0), whose UVs are the
// panel coordinates scaled by uv_scale and moved to uv_origin (so each island has one density of
// its own). `notch` leaves out the quads in the upper right quarter (an L-shaped island).
void add_panel(gg::TriMesh* m, double w, double h, int nx, int ny, double z0, Eigen::Vector2d uv_origin,
               double uv_scale, bool notch) {
  const int base = int(m->V.rows()), ubase = int(m->UV.rows());
  const int nv = (nx + 1) * (ny + 1);
  m->V.conservativeResize(base + nv, 3);
  m->UV.conservativeResize(ubase + nv, 2);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = w * i / nx, y = h * j / ny;
      m->V.row(base + j * (nx + 1) + i) << x, y, z0;
      m->UV.row(ubase + j * (nx + 1) + i) = (uv_origin + uv_scale * Eigen::Vector2d(x, y)).transpose();
    }
  std::vector<Eigen::Vector3i> faces;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (notch && 2 * i >= nx && 2 * j >= ny) continue;
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      faces.emplace_back(a, b, d);
      faces.emplace_back(a, d, c);
    }
  const int f0 = int(m->F.rows());
  m->F.conservativeResize(f0 + int(faces.size()), 3);
  m->FUV.conservativeResize(f0 + int(faces.size()), 3);
  for (std::size_t k = 0; k < faces.size(); ++k) {
    m->F.row(f0 + k) = (faces[k] + Eigen::Vector3i::Constant(base)).transpose();
    m->FUV.row(f0 + k) = (faces[k] + Eigen::Vector3i::Constant(ubase)).transpose();
  }
}

// Five islands of different shapes and densities crowded into the lower left of the atlas (the
// situation of the demo template: a quarter of the atlas used).
gg::TriMesh crowded_layout() {
  gg::TriMesh m;
  m.V.resize(0, 3);
  m.F.resize(0, 3);
  m.UV.resize(0, 2);
  m.FUV.resize(0, 3);
  add_panel(&m, 0.6, 0.7, 6, 7, 0.0, {0.02, 0.02}, 0.2, true);     // body panel, L-shaped
  add_panel(&m, 0.6, 0.7, 6, 7, 0.1, {0.16, 0.02}, 0.2, false);    // back panel
  add_panel(&m, 0.25, 0.3, 5, 6, 0.2, {0.30, 0.02}, 0.35, false);  // sleeve, denser in UV
  add_panel(&m, 0.25, 0.3, 5, 6, 0.3, {0.02, 0.18}, 0.1, false);   // sleeve, sparser
  add_panel(&m, 0.9, 0.08, 9, 2, 0.4, {0.02, 0.25}, 0.2, false);   // a long thin waistband
  return m;
}

double uv_area(const gg::MatX2d& UV, const gg::MatX3i& FUV, int f) {
  const Eigen::Vector2d a = UV.row(FUV(f, 0)), b = UV.row(FUV(f, 1)), c = UV.row(FUV(f, 2));
  return 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

double area3(const gg::TriMesh& m, int f) {
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

// Each island's faces rasterised into its own mask (4x supersampled atlas texels: a sample is in a
// triangle when inside or on it).
std::vector<cv::Mat> island_masks(const gg::MatX2d& UV, const gg::MatX3i& FUV, const Eigen::VectorXi& island,
                                  int islands, int samples) {
  std::vector<cv::Mat> masks(islands);
  for (auto& m : masks) m = cv::Mat::zeros(samples, samples, CV_8U);
  for (Eigen::Index f = 0; f < FUV.rows(); ++f) {
    std::vector<cv::Point> pts;
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) p[k] = UV.row(FUV(f, k)).transpose() * samples;
    const Eigen::Vector2d lo = p[0].cwiseMin(p[1]).cwiseMin(p[2]), hi = p[0].cwiseMax(p[1]).cwiseMax(p[2]);
    for (int y = std::max(0, int(lo.y()) - 1); y <= std::min(samples - 1, int(hi.y()) + 1); ++y)
      for (int x = std::max(0, int(lo.x()) - 1); x <= std::min(samples - 1, int(hi.x()) + 1); ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        double s[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d e = p[(k + 1) % 3] - p[k], d = q - p[k];
          s[k] = e.x() * d.y() - e.y() * d.x();
        }
        const bool inside = (s[0] >= 0 && s[1] >= 0 && s[2] >= 0) || (s[0] <= 0 && s[1] <= 0 && s[2] <= 0);
        if (inside) masks[island(f)].at<unsigned char>(y, x) = 255;
      }
  }
  return masks;
}

}  // namespace

TEST(PackUvIslands, FillsTheAtlasWithoutOverlapAndKeepsThePadding) {
  const gg::TriMesh m = crowded_layout();
  gg::PackUvOptions o;
  o.atlas_size = 256;
  o.padding = 6;
  const gg::PackedUvs p = gg::pack_uv_islands(m.V, m.F, m.UV, m.FUV, o);
  ASSERT_EQ(p.islands.size(), 5u);
  EXPECT_LT(p.coverage_before, 0.12);
  EXPECT_GT(p.coverage_after, 0.55) << "skyline packing of these five panels";
  std::printf("coverage %.3f -> %.3f\n", p.coverage_before, p.coverage_after);
  EXPECT_GT(p.coverage_after, 4.0 * p.coverage_before);
  for (Eigen::Index t = 0; t < p.UV.rows(); ++t) {
    EXPECT_GE(p.UV(t, 0), 0.0);
    EXPECT_LE(p.UV(t, 0), 1.0);
    EXPECT_GE(p.UV(t, 1), 0.0);
    EXPECT_LE(p.UV(t, 1), 1.0);
  }
  // Rasterised at 4 samples per texel: no sample in two islands, and no two islands closer than
  // the padding (each island's mask grown by padding - 1/4 texels meets no other island).
  const int ss = 4, samples = o.atlas_size * ss;
  const std::vector<cv::Mat> masks = island_masks(p.UV, m.FUV, p.face_island, 5, samples);
  cv::Mat others_sum = cv::Mat::zeros(samples, samples, CV_32S);
  for (const cv::Mat& k : masks) {
    cv::Mat k32;
    cv::Mat(k / 255).convertTo(k32, CV_32S);
    others_sum += k32;
  }
  double max_count = 0;
  cv::minMaxLoc(others_sum, nullptr, &max_count);
  EXPECT_EQ(max_count, 1.0) << "overlapping islands";
  const int grow = o.padding * ss - 1;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * grow + 1, 2 * grow + 1));
  for (std::size_t i = 0; i < masks.size(); ++i) {
    cv::Mat grown;
    cv::dilate(masks[i], grown, kernel);
    for (std::size_t j = 0; j < masks.size(); ++j) {
      if (i == j) continue;
      EXPECT_EQ(cv::countNonZero(grown & masks[j]), 0) << "islands " << i << " and " << j << " closer than the padding";
    }
    // Half the padding to the atlas border.
    EXPECT_EQ(cv::countNonZero(masks[i].rowRange(0, o.padding / 2 * ss - 1)), 0);
    EXPECT_EQ(cv::countNonZero(masks[i].colRange(0, o.padding / 2 * ss - 1)), 0);
    EXPECT_EQ(cv::countNonZero(masks[i].rowRange(samples - o.padding / 2 * ss + 1, samples)), 0);
    EXPECT_EQ(cv::countNonZero(masks[i].colRange(samples - o.padding / 2 * ss + 1, samples)), 0);
  }
}

TEST(PackUvIslands, EveryIslandKeepsItsShapeAtOneTexelDensity) {
  const gg::TriMesh m = crowded_layout();
  const gg::PackedUvs p = gg::pack_uv_islands(m.V, m.F, m.UV, m.FUV, {.atlas_size = 512, .padding = 8});
  // One density everywhere: texels per metre from every face agree with the reported one
  // (the input islands had densities differing by 3.5x).
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const double density = 512.0 * std::sqrt(uv_area(p.UV, m.FUV, int(f)) / area3(m, int(f)));
    EXPECT_NEAR(density, p.texels_per_metre, 1e-6 * p.texels_per_metre) << "face " << f;
  }
  // A similarity per island: every UV edge scales by the island's factor (lengths), and the
  // orientation is kept (no mirroring: signed areas keep their sign).
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const gg::PackedIsland& is = p.islands[p.face_island(f)];
    for (int k = 0; k < 3; ++k) {
      const int a = m.FUV(f, k), b = m.FUV(f, (k + 1) % 3);
      EXPECT_NEAR((p.UV.row(b) - p.UV.row(a)).norm(), is.scale * (m.UV.row(b) - m.UV.row(a)).norm(), 1e-9);
    }
    const auto signed_area = [&](const gg::MatX2d& UV) {
      const Eigen::Vector2d a = UV.row(m.FUV(f, 0)), b = UV.row(m.FUV(f, 1)), c = UV.row(m.FUV(f, 2));
      return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    };
    EXPECT_GT(signed_area(p.UV) * signed_area(m.UV), 0.0);
  }
}

TEST(PackUvIslands, WithoutRotationNoIslandTurnsAndUnusedUvsStay) {
  gg::TriMesh m = crowded_layout();
  m.UV.conservativeResize(m.UV.rows() + 1, 2);
  m.UV.row(m.UV.rows() - 1) << 0.75, 0.5;  // referenced by no face
  const gg::PackedUvs p = gg::pack_uv_islands(m.V, m.F, m.UV, m.FUV, {.atlas_size = 256, .padding = 4, .allow_rotation = false});
  for (const gg::PackedIsland& is : p.islands) EXPECT_FALSE(is.rotated);
  EXPECT_EQ(p.UV.row(p.UV.rows() - 1), m.UV.row(m.UV.rows() - 1));
  EXPECT_GT(p.coverage_after, 0.4);
}

TEST(PackUvIslands, RefusesAMeshWithoutUvsAndAPaddingWithNoRoom) {
  gg::TriMesh m = crowded_layout();
  EXPECT_THROW(gg::pack_uv_islands(m.V, m.F, gg::MatX2d(0, 2), gg::MatX3i(0, 3)), gg::InvalidInputError);
  EXPECT_THROW(gg::pack_uv_islands(m.V, m.F, m.UV, m.FUV, {.atlas_size = 32, .padding = 16}), gg::InvalidInputError);
}
