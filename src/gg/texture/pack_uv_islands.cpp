#include "gg/texture/pack_uv_islands.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/mesh/connectivity.h"

namespace gg {
namespace {

constexpr int kNone = std::numeric_limits<int>::max();

struct Island {
  std::vector<int> faces;
  std::vector<int> uvs;        // the UV vertices its faces use
  double metres_per_uv = 0.0;  // sqrt(3D area / UV area): one UV length in surface metres
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();  // UV bounding box
};

// The island's metric coordinates (UV minimum at the origin, 3D-scaled), optionally turned by 90°
// counter-clockwise about the origin and shifted back into the positive quadrant.
Eigen::Vector2d metric(const Island& is, const Eigen::Vector2d& uv, bool rotated) {
  const Eigen::Vector2d q = is.metres_per_uv * (uv - is.lo);
  if (!rotated) return q;
  const double h = is.metres_per_uv * (is.hi.y() - is.lo.y());
  return {h - q.y(), q.x()};
}

// A rasterised, dilated island: for every column of its cells the lowest occupied row and one
// past the highest (kNone / -1 for an empty column).
struct Profile {
  int width = 0, height = 0;
  std::vector<int> bottom, top;
  long cells = 0;
};

// Separating-axis test of a triangle against the closed cell [x, x+1] x [y, y+1].
bool triangle_touches_cell(const Eigen::Vector2d p[3], int x, int y) {
  const Eigen::Vector2d c(x + 0.5, y + 0.5);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d e = p[(k + 1) % 3] - p[k];
    const Eigen::Vector2d n(-e.y(), e.x());
    double lo = n.dot(p[0]), hi = lo;
    for (int i = 1; i < 3; ++i) {
      lo = std::min(lo, n.dot(p[i]));
      hi = std::max(hi, n.dot(p[i]));
    }
    const double r = 0.5 * (std::abs(n.x()) + std::abs(n.y()));
    const double m = n.dot(c);
    if (m + r < lo || m - r > hi) return false;
  }
  return true;  // the cell range came from the triangle's bounding box: the box axes overlap
}

// Rasterises the island at `cells_per_metre` (conservatively: every cell a triangle touches) with
// a margin of `r` cells on each side, dilated by r cells (Chebyshev), into column profiles.
Profile rasterise(const Island& is, const MatX2d& UV, const MatX3i& FUV, double cells_per_metre, int r,
                  bool rotated) {
  const double w_m = is.metres_per_uv * (is.hi.x() - is.lo.x());
  const double h_m = is.metres_per_uv * (is.hi.y() - is.lo.y());
  const double ext_x = (rotated ? h_m : w_m) * cells_per_metre, ext_y = (rotated ? w_m : h_m) * cells_per_metre;
  const int w = int(std::floor(ext_x)) + 1, h = int(std::floor(ext_y)) + 1;
  Profile p;
  p.width = w + 2 * r;
  p.height = h + 2 * r;
  std::vector<unsigned char> raw(std::size_t(w) * h, 0);
  for (int f : is.faces) {
    Eigen::Vector2d t[3];
    for (int k = 0; k < 3; ++k) t[k] = cells_per_metre * metric(is, UV.row(FUV(f, k)).transpose(), rotated);
    const Eigen::Vector2d lo = t[0].cwiseMin(t[1]).cwiseMin(t[2]), hi = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
    const int x0 = std::clamp(int(std::floor(lo.x())), 0, w - 1), x1 = std::clamp(int(std::floor(hi.x())), 0, w - 1);
    const int y0 = std::clamp(int(std::floor(lo.y())), 0, h - 1), y1 = std::clamp(int(std::floor(hi.y())), 0, h - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (!raw[std::size_t(y) * w + x] && triangle_touches_cell(t, x, y)) raw[std::size_t(y) * w + x] = 1;
  }
  // Dilation by r: first along rows into a column-wise [lowest, highest] row per column of the
  // row-dilated image, then the column profiles widen by r rows (a column's span is filled, so
  // dilating it along the column is the same as dilating its ends).
  std::vector<int> col_lo(p.width, kNone), col_hi(p.width, -1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (raw[std::size_t(y) * w + x])
        for (int X = x; X <= x + 2 * r; ++X) {
          col_lo[X] = std::min(col_lo[X], y + r);
          col_hi[X] = std::max(col_hi[X], y + r);
        }
  p.bottom.assign(p.width, kNone);
  p.top.assign(p.width, -1);
  for (int x = 0; x < p.width; ++x) {
    if (col_hi[x] < 0) continue;
    p.bottom[x] = col_lo[x] - r;
    p.top[x] = col_hi[x] + r + 1;
    p.cells += p.top[x] - p.bottom[x];
  }
  return p;
}

struct Placement {
  bool rotated = false;
  int x = 0, y = 0;  // cell offset of the profile's origin
};

// Skyline packing of every island at `cells_per_metre` into a grid of `grid` cells; returns false
// when some island does not fit.
bool pack(const std::vector<Island>& islands, const std::vector<int>& order, const MatX2d& UV,
          const MatX3i& FUV, double cells_per_metre, int r, int grid, bool allow_rotation,
          std::vector<Placement>* out) {
  std::vector<int> sky(grid, 0);
  out->assign(islands.size(), {});
  for (int i : order) {
    bool found = false;
    long best_top = 0, best_waste = 0;
    Placement best;
    for (int rot = 0; rot < (allow_rotation ? 2 : 1); ++rot) {
      const Profile p = rasterise(islands[i], UV, FUV, cells_per_metre, r, rot == 1);
      if (p.width > grid || p.height > grid) continue;
      for (int x = 0; x + p.width <= grid; ++x) {
        int y = 0;
        for (int j = 0; j < p.width; ++j)
          if (p.bottom[j] != kNone) y = std::max(y, sky[x + j] - p.bottom[j]);
        if (y + p.height > grid) continue;
        long waste = 0;
        for (int j = 0; j < p.width; ++j)
          if (p.bottom[j] != kNone) waste += y + p.bottom[j] - sky[x + j];
        const long top = y + p.height;
        if (!found || top < best_top || (top == best_top && waste < best_waste)) {
          found = true;
          best_top = top;
          best_waste = waste;
          best = {rot == 1, x, y};
        }
      }
    }
    if (!found) return false;
    const Profile p = rasterise(islands[i], UV, FUV, cells_per_metre, r, best.rotated);
    for (int j = 0; j < p.width; ++j)
      if (p.top[j] >= 0) sky[best.x + j] = std::max(sky[best.x + j], best.y + p.top[j]);
    (*out)[i] = best;
  }
  return true;
}

double uv_area(const Eigen::Ref<const MatX2d>& UV, const Eigen::Ref<const MatX3i>& FUV, int f) {
  const Eigen::Vector2d a = UV.row(FUV(f, 0)), b = UV.row(FUV(f, 1)), c = UV.row(FUV(f, 2));
  return 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

}  // namespace

PackedUvs pack_uv_islands(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          const Eigen::Ref<const MatX2d>& UV_in, const Eigen::Ref<const MatX3i>& FUV_in,
                          const PackUvOptions& o) {
  if (UV_in.rows() == 0 || FUV_in.rows() != F.rows()) {
    throw InvalidInputError("--repack-uvs: the mesh has no UVs to repack");
  }
  if (o.atlas_size < 1 || o.padding < 0) {
    throw InvalidInputError(fmt::format("--repack-uvs: atlas size {} / padding {} out of range", o.atlas_size, o.padding));
  }
  const MatX2d UV = UV_in;
  const MatX3i FUV = FUV_in;
  // Islands: faces connected through shared UV vertices (so each UV vertex is in one island).
  const Connectivity c = build_connectivity(FUV, int(UV.rows()));
  PackedUvs out;
  out.face_island = c.vertex_components.face_component;
  std::vector<Island> islands(c.vertex_components.count);
  std::vector<double> area3(islands.size(), 0.0), area2(islands.size(), 0.0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int i = out.face_island(f);
    islands[i].faces.push_back(int(f));
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), cc = V.row(F(f, 2));
    area3[i] += 0.5 * (b - a).cross(cc - a).norm();
    area2[i] += uv_area(UV, FUV, int(f));
    out.coverage_before += uv_area(UV, FUV, int(f));
  }
  std::vector<char> seen(UV.rows(), 0);
  for (std::size_t i = 0; i < islands.size(); ++i) {
    Island& is = islands[i];
    is.lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    is.hi = -is.lo;
    for (int f : is.faces)
      for (int k = 0; k < 3; ++k) {
        const int t = FUV(f, k);
        if (!seen[t]) is.uvs.push_back(t);
        seen[t] = 1;
        is.lo = is.lo.cwiseMin(UV.row(t).transpose());
        is.hi = is.hi.cwiseMax(UV.row(t).transpose());
      }
    // An island flat in UV or in 3D has no meaningful density: it shrinks to a point (one cell).
    is.metres_per_uv = area2[i] > 0 && area3[i] > 0 ? std::sqrt(area3[i] / area2[i]) : 0.0;
  }
  const double total3 = std::accumulate(area3.begin(), area3.end(), 0.0);
  if (!(total3 > 0)) throw InvalidInputError("--repack-uvs: the mesh has no surface area");

  // Cells of at most 1024 per side (one texel each up to a 1024 atlas), padding split between
  // the two islands that meet (or an island and the border).
  const int cell = std::max(1, (o.atlas_size + 1023) / 1024);
  const int grid = o.atlas_size / cell;
  const int r = (o.padding / 2 + cell - 1) / cell;
  std::vector<int> order(islands.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return area3[a] > area3[b]; });

  // The largest density that fits: at most all of the atlas covered, bisected down from there.
  double hi = double(grid) / std::sqrt(total3), lo = 0.0;
  std::vector<Placement> placement, trial;
  if (!pack(islands, order, UV, FUV, 1e-9 * hi, r, grid, o.allow_rotation, &placement)) {
    throw InvalidInputError(fmt::format("--repack-uvs: {} islands with a padding of {} texels do not fit a {} atlas",
                                        islands.size(), o.padding, o.atlas_size));
  }
  lo = 1e-9 * hi;
  for (int it = 0; it < 22; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (pack(islands, order, UV, FUV, mid, r, grid, o.allow_rotation, &trial)) {
      lo = mid;
      placement = trial;
    } else {
      hi = mid;
    }
  }
  const double cells_per_metre = lo;
  out.texels_per_metre = cells_per_metre * cell;
  out.UV = UV;
  out.islands.resize(islands.size());
  const double texel = 1.0 / double(o.atlas_size);
  for (std::size_t i = 0; i < islands.size(); ++i) {
    const Island& is = islands[i];
    const Placement& p = placement[i];
    PackedIsland& pi = out.islands[i];
    pi.rotated = p.rotated;
    pi.scale = is.metres_per_uv * out.texels_per_metre * texel;
    pi.offset = Eigen::Vector2d(double(p.x + r), double(p.y + r)) * cell * texel;
    for (int t : is.uvs) {
      const Eigen::Vector2d q = metric(is, UV.row(t).transpose(), p.rotated) * out.texels_per_metre * texel;
      out.UV.row(t) = (pi.offset + q).transpose();
    }
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) out.coverage_after += uv_area(out.UV, FUV, int(f));
  return out;
}

}  // namespace gg
