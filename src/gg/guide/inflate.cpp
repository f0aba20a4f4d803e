#include "gg/guide/inflate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/geometry/dirichlet_poisson.h"
#include "gg/geometry/umbrella_smooth.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/polyline.h"
#include "gg/mesh/split_edges.h"

namespace gg {
namespace {

constexpr int kMinCells = 20;
constexpr int kMinPixels = 20;
constexpr int kPad = 2;                 // empty cells around the bounding box
constexpr double kRimMaxShift = 0.7;    // in cells: how far rim smoothing may move a vertex

// Cell occupancy on a regular grid; cells outside [0, nx) × [0, ny) read as empty.
struct CellGrid {
  int nx = 0, ny = 0;
  std::vector<unsigned char> in;  // row-major, row j from the top
  std::vector<double> coverage;   // fraction of the cell's area inside the mask
  bool at(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny && in[j * nx + i]; }
  void set(int i, int j, bool v) { in[j * nx + i] = v ? 1 : 0; }
};

// Bilinear interpolation of an integral image is exact for a piecewise-constant image.
double integral_at(const cv::Mat& I, double x, double y) {
  x = std::clamp(x, 0.0, static_cast<double>(I.cols - 1));
  y = std::clamp(y, 0.0, static_cast<double>(I.rows - 1));
  const int x0 = std::min(static_cast<int>(x), I.cols - 2), y0 = std::min(static_cast<int>(y), I.rows - 2);
  const double fx = x - x0, fy = y - y0;
  const double a = I.at<double>(y0, x0), b = I.at<double>(y0, x0 + 1);
  const double c = I.at<double>(y0 + 1, x0), d = I.at<double>(y0 + 1, x0 + 1);
  return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
}

// 4-connected components of cells with in == value; returns labels (-1 for other cells) and sizes.
std::vector<int> label_cells(const CellGrid& g, bool value, std::vector<int>& sizes) {
  std::vector<int> label(static_cast<size_t>(g.nx) * g.ny, -1);
  sizes.clear();
  std::queue<int> q;
  for (int start = 0; start < g.nx * g.ny; ++start) {
    if (label[start] >= 0 || static_cast<bool>(g.in[start]) != value) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    label[start] = id;
    q.push(start);
    while (!q.empty()) {
      const int c = q.front();
      q.pop();
      ++sizes[id];
      const int i = c % g.nx, j = c / g.nx;
      const std::array<std::array<int, 2>, 4> nb{{{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}}};
      for (const auto& [a, b] : nb) {
        if (a < 0 || b < 0 || a >= g.nx || b >= g.ny) continue;
        const int n = b * g.nx + a;
        if (label[n] >= 0 || static_cast<bool>(g.in[n]) != value) continue;
        label[n] = id;
        q.push(n);
      }
    }
  }
  return label;
}

// Joins cells that touch only at a corner by filling one of the two other cells of the 2×2 block.
void resolve_diagonals(CellGrid& g) {
  bool changed = true;
  while (changed) {
    changed = false;
    for (int j = 0; j + 1 < g.ny; ++j) {
      for (int i = 0; i + 1 < g.nx; ++i) {
        const bool a = g.at(i, j), b = g.at(i + 1, j), c = g.at(i, j + 1), d = g.at(i + 1, j + 1);
        int fill_i = -1, fill_j = -1;
        if (a && d && !b && !c) {
          const bool pick_b = g.coverage[j * g.nx + i + 1] >= g.coverage[(j + 1) * g.nx + i];
          fill_i = pick_b ? i + 1 : i;
          fill_j = pick_b ? j : j + 1;
        } else if (b && c && !a && !d) {
          const bool pick_a = g.coverage[j * g.nx + i] >= g.coverage[(j + 1) * g.nx + i + 1];
          fill_i = pick_a ? i : i + 1;
          fill_j = pick_a ? j : j + 1;
        }
        if (fill_i >= 0) {
          g.set(fill_i, fill_j, true);
          changed = true;
        }
      }
    }
  }
}

// Keeps the largest 4-connected component of inside cells and fills holes smaller than
// kMinHoleCells. Neither step can create a diagonal-only contact (a removed or filled cell takes
// its whole 4-connected component with it).
void keep_largest_fill_small_holes(CellGrid& g) {
  std::vector<int> sizes;
  std::vector<int> label = label_cells(g, true, sizes);
  if (sizes.empty()) return;
  const int best = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (size_t c = 0; c < label.size(); ++c) g.in[c] = label[c] == best ? 1 : 0;

  label = label_cells(g, false, sizes);
  std::vector<unsigned char> touches_border(sizes.size(), 0);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      if (i == 0 || j == 0 || i == g.nx - 1 || j == g.ny - 1) {
        const int l = label[j * g.nx + i];
        if (l >= 0) touches_border[l] = 1;
      }
    }
  }
  for (size_t c = 0; c < label.size(); ++c) {
    const int l = label[c];
    if (l >= 0 && !touches_border[l] && sizes[l] < kMinHoleCells) g.in[c] = 1;
  }
}

}  // namespace

InflateResult inflate_mask(const cv::Mat& mask, const InflateOptions& options) {
  if (!(options.depth_to_width > 0) || !std::isfinite(options.depth_to_width)) {
    throw InvalidInputError(fmt::format("inflate_mask: depth_to_width must be positive, got {}",
                                        options.depth_to_width));
  }
  if (options.grid_side < 8) {
    throw InvalidInputError(
        fmt::format("inflate_mask: grid_side must be at least 8, got {}", options.grid_side));
  }
  if (options.rim_smoothing < 0) {
    throw InvalidInputError(fmt::format("inflate_mask: rim_smoothing must be >= 0, got {}",
                                        options.rim_smoothing));
  }
  if (mask.empty()) throw InvalidInputError("inflate_mask: the mask is empty (no pixels)");
  if (mask.type() != CV_8UC1) {
    throw InvalidInputError(fmt::format(
        "inflate_mask: the mask must be 8-bit single-channel, got {} channel(s) of depth {}",
        mask.channels(), mask.depth()));
  }

  // Largest 8-connected component of the mask.
  cv::Mat bin = mask > 127;
  cv::Mat labels, stats, centroids;
  const int n_labels = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int l = 1; l < n_labels; ++l) {
    const int area = stats.at<int>(l, cv::CC_STAT_AREA);
    if (area > best_area) {
      best_area = area;
      best = l;
    }
  }
  if (best < 0) throw InvalidInputError("inflate_mask: the mask is empty (no pixel > 127)");
  if (best_area < kMinPixels) {
    throw InvalidInputError(fmt::format(
        "inflate_mask: the mask's largest component has {} pixels, too small to mesh (at least {})",
        best_area, kMinPixels));
  }
  const int bx = stats.at<int>(best, cv::CC_STAT_LEFT), by = stats.at<int>(best, cv::CC_STAT_TOP);
  const int bw = stats.at<int>(best, cv::CC_STAT_WIDTH), bh = stats.at<int>(best, cv::CC_STAT_HEIGHT);
  const double S = 0.5 * std::max(bw, bh);
  const double cx = bx + 0.5 * bw, cy = by + 0.5 * bh;

  // Grid over the bounding box (plus kPad empty cells), centred on it; cell size cs pixels.
  const double cs = 2.0 * S / options.grid_side;
  CellGrid g;
  g.nx = static_cast<int>(std::ceil(bw / cs - 1e-9)) + 2 * kPad;
  g.ny = static_cast<int>(std::ceil(bh / cs - 1e-9)) + 2 * kPad;
  const double gx0 = cx - 0.5 * g.nx * cs, gy0 = cy - 0.5 * g.ny * cs;
  {
    cv::Mat comp;
    cv::compare(labels, best, comp, cv::CMP_EQ);
    comp.convertTo(comp, CV_8U, 1.0 / 255.0);
    cv::Mat I;
    cv::integral(comp, I, CV_64F);
    g.in.assign(static_cast<size_t>(g.nx) * g.ny, 0);
    g.coverage.assign(g.in.size(), 0.0);
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const double xa = gx0 + i * cs, xb = xa + cs, ya = gy0 + j * cs, yb = ya + cs;
        const double area = integral_at(I, xb, yb) - integral_at(I, xa, yb) -
                            integral_at(I, xb, ya) + integral_at(I, xa, ya);
        const double cov = area / (cs * cs);
        g.coverage[j * g.nx + i] = cov;
        g.in[j * g.nx + i] = cov > 0.5 ? 1 : 0;
      }
    }
  }
  resolve_diagonals(g);
  keep_largest_fill_small_holes(g);
  const int n_cells = static_cast<int>(std::count(g.in.begin(), g.in.end(), 1));
  if (n_cells < kMinCells) {
    throw InvalidInputError(fmt::format(
        "inflate_mask: the mask covers only {} grid cells of {:.3g} px, too small to mesh (at least "
        "{}); raise grid_side",
        n_cells, cs, kMinCells));
  }

  // Corner vertices: corner (i, j) touches cells (i-1..i, j-1..j).
  const int cx_n = g.nx + 1;
  std::vector<int> corner_id(static_cast<size_t>(cx_n) * (g.ny + 1), -1);
  std::vector<double> vx, vy;
  std::vector<unsigned char> rim;
  for (int j = 0; j <= g.ny; ++j) {
    for (int i = 0; i <= g.nx; ++i) {
      const int n_in = g.at(i - 1, j - 1) + g.at(i, j - 1) + g.at(i - 1, j) + g.at(i, j);
      if (n_in == 0) continue;
      corner_id[j * cx_n + i] = static_cast<int>(vx.size());
      vx.push_back((gx0 + i * cs - cx) / S);
      vy.push_back((cy - (gy0 + j * cs)) / S);
      rim.push_back(n_in < 4 ? 1 : 0);
    }
  }
  auto cid = [&](int i, int j) { return corner_id[j * cx_n + i]; };

  // Two triangles per cell, counter-clockwise with y up; the diagonal avoids joining two rim
  // vertices where the other one does not, else alternates.
  std::vector<std::array<int, 3>> tris;
  tris.reserve(2 * static_cast<size_t>(n_cells));
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      if (!g.at(i, j)) continue;
      const int v00 = cid(i, j), v10 = cid(i + 1, j), v01 = cid(i, j + 1), v11 = cid(i + 1, j + 1);
      const bool rr1 = rim[v01] && rim[v10], rr2 = rim[v00] && rim[v11];
      bool d1 = (i + j) % 2 == 0;
      if (rr1 != rr2) d1 = rr2;
      if (d1) {
        tris.push_back({v01, v11, v10});
        tris.push_back({v01, v10, v00});
      } else {
        tris.push_back({v00, v01, v11});
        tris.push_back({v00, v11, v10});
      }
    }
  }

  // Split every interior edge whose two ends lie on the rim at its midpoint.
  MatX3i F2(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f) {
    for (int k = 0; k < 3; ++k) F2(static_cast<Eigen::Index>(f), k) = tris[f][k];
  }
  MatX3d V2 = MatX3d::Zero(static_cast<Eigen::Index>(vx.size()), 3);
  for (size_t v = 0; v < vx.size(); ++v) {
    V2(static_cast<Eigen::Index>(v), 0) = vx[v];
    V2(static_cast<Eigen::Index>(v), 1) = vy[v];
  }
  {
    const Connectivity conn = build_connectivity(F2, static_cast<int>(V2.rows()));
    std::vector<bool> split(static_cast<size_t>(conn.num_edges()), false);
    for (int e = 0; e < conn.num_edges(); ++e) {
      split[static_cast<size_t>(e)] = conn.num_edge_faces(e) == 2 && rim[conn.E(e, 0)] && rim[conn.E(e, 1)];
    }
    EdgeSplit cut = split_edges(V2, F2, conn, split);
    V2 = std::move(cut.V);
    F2 = std::move(cut.F);
    rim.resize(static_cast<size_t>(V2.rows()), 0);
  }
  const int nv = static_cast<int>(V2.rows());

  // Rim smoothing along the loops, each vertex kept near its grid position.
  const double max_shift = kRimMaxShift * cs / S;
  for (const BoundaryLoop& loop : boundary_loops(V2, F2)) {
    const int n = static_cast<int>(loop.vertices.size());
    Eigen::MatrixX2d P0(n, 2);
    for (int k = 0; k < n; ++k) P0.row(k) = V2.row(loop.vertices[k]).head<2>();
    const Eigen::MatrixX2d P = smooth_closed_polyline(P0, options.rim_smoothing, max_shift);
    for (int k = 0; k < n; ++k) V2.row(loop.vertices[k]).head<2>() = P.row(k);
  }

  // Interior relaxation (neighbour averages, rim fixed) so triangles next to the moved rim do not
  // become slivers; a regular grid interior is a fixed point.
  std::vector<bool> on_rim(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) on_rim[static_cast<size_t>(v)] = rim[v] != 0;
  if (options.rim_smoothing > 0) {
    V2 = umbrella_smooth(V2, build_connectivity(F2, nv), on_rim, options.rim_smoothing);
  }

  // Poisson problem: -Δh = 1 inside, h = 0 on the rim.
  std::vector<int> interior_index(static_cast<size_t>(nv), -1);
  int n_int = 0;
  for (int v = 0; v < nv; ++v) {
    if (!rim[v]) interior_index[v] = n_int++;
  }
  if (n_int == 0) throw InvalidInputError("inflate_mask: the mask has no interior to inflate");
  const Eigen::VectorXd h = solve_dirichlet_poisson(V2, F2, on_rim, Eigen::VectorXd::Ones(nv));
  Eigen::VectorXd zf = Eigen::VectorXd::Zero(nv);
  for (int v = 0; v < nv; ++v) {
    if (interior_index[v] >= 0) zf(v) = std::sqrt(std::max(h(v), 0.0));
  }
  const double width = V2.col(0).maxCoeff() - V2.col(0).minCoeff();
  const double zmax = zf.maxCoeff();
  if (!(zmax > 0)) throw SolverError("inflate_mask: the Poisson solution is zero");
  zf *= options.depth_to_width * width / (2.0 * zmax);

  // Front shell (+z) on all vertices, back shell (−z) on new copies of the interior ones.
  InflateResult result;
  TriMesh& mesh = result.mesh;
  mesh.V.resize(nv + n_int, 3);
  mesh.V.topRows(nv) = V2;
  mesh.V.col(2).head(nv) = zf;
  std::vector<int> back(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    if (interior_index[v] >= 0) {
      back[v] = nv + interior_index[v];
      mesh.V.row(back[v]) << V2(v, 0), V2(v, 1), -zf(v);
    } else {
      back[v] = v;
    }
  }
  const Eigen::Index nf = F2.rows();
  mesh.F.resize(2 * nf, 3);
  mesh.F.topRows(nf) = F2;
  for (Eigen::Index f = 0; f < nf; ++f) {
    mesh.F.row(nf + f) << back[F2(f, 0)], back[F2(f, 2)], back[F2(f, 1)];
  }
  // make_pixel_from_xy(S, cx, cy), written out: gg_guide does not link gg_render.
  result.pixel_from_xy << S, 0.0, cx, 0.0, -S, cy;
  return result;
}

}  // namespace gg
