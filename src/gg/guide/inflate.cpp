#include "gg/guide/inflate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <string>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/geometry/cotmatrix.h"
#include "gg/geometry/massmatrix.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/edges.h"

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
  {
    const EdgeTopology topo = build_edge_topology(F2);
    std::vector<int> mid(static_cast<size_t>(topo.num_edges()), -1);
    bool any = false;
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int a = topo.E(e, 0), b = topo.E(e, 1);
      if (topo.num_edge_faces(e) == 2 && rim[a] && rim[b]) {
        mid[e] = static_cast<int>(vx.size());
        vx.push_back(0.5 * (vx[a] + vx[b]));
        vy.push_back(0.5 * (vy[a] + vy[b]));
        rim.push_back(0);
        any = true;
      }
    }
    if (any) {
      std::vector<std::array<int, 3>> out;
      out.reserve(tris.size() + 64);
      for (Eigen::Index f = 0; f < F2.rows(); ++f) {
        const std::array<int, 3> v{F2(f, 0), F2(f, 1), F2(f, 2)};
        const std::array<int, 3> m{mid[topo.FE(f, 0)], mid[topo.FE(f, 1)], mid[topo.FE(f, 2)]};
        const int n_split = (m[0] >= 0) + (m[1] >= 0) + (m[2] >= 0);
        if (n_split == 0) {
          out.push_back(v);
        } else if (n_split == 3) {
          out.push_back({v[0], m[0], m[2]});
          out.push_back({m[0], v[1], m[1]});
          out.push_back({m[2], m[1], v[2]});
          out.push_back({m[0], m[1], m[2]});
        } else if (n_split == 1) {
          const int k = m[0] >= 0 ? 0 : (m[1] >= 0 ? 1 : 2);
          const int a = v[k], b = v[(k + 1) % 3], c = v[(k + 2) % 3], mk = m[k];
          out.push_back({a, mk, c});
          out.push_back({mk, b, c});
        } else {
          // Edges k and k+1 split, edge k+2 kept.
          const int k = m[0] < 0 ? 1 : (m[1] < 0 ? 2 : 0);
          const int a = v[k], b = v[(k + 1) % 3], c = v[(k + 2) % 3];
          const int mk = m[k], mk1 = m[(k + 1) % 3];
          out.push_back({mk, b, mk1});
          out.push_back({a, mk, mk1});
          out.push_back({a, mk1, c});
        }
      }
      tris.swap(out);
      F2.resize(static_cast<Eigen::Index>(tris.size()), 3);
      for (size_t f = 0; f < tris.size(); ++f) {
        for (int k = 0; k < 3; ++k) F2(static_cast<Eigen::Index>(f), k) = tris[f][k];
      }
    }
  }

  const int nv = static_cast<int>(vx.size());
  MatX3d V2 = MatX3d::Zero(nv, 3);
  for (int v = 0; v < nv; ++v) {
    V2(v, 0) = vx[v];
    V2(v, 1) = vy[v];
  }

  // Rim smoothing along the loops, each vertex kept near its grid position.
  const double max_shift = kRimMaxShift * cs / S;
  const std::vector<BoundaryLoop> loops = boundary_loops(V2, F2);
  for (const BoundaryLoop& loop : loops) {
    const int n = static_cast<int>(loop.vertices.size());
    if (n < 3) continue;
    Eigen::MatrixX2d P(n, 2), P0(n, 2);
    for (int k = 0; k < n; ++k) P0.row(k) = V2.row(loop.vertices[k]).head<2>();
    P = P0;
    for (int pass = 0; pass < options.rim_smoothing; ++pass) {
      Eigen::MatrixX2d Q(n, 2);
      for (int k = 0; k < n; ++k) {
        Q.row(k) = 0.5 * P.row(k) + 0.25 * (P.row((k + n - 1) % n) + P.row((k + 1) % n));
        const Eigen::RowVector2d d = Q.row(k) - P0.row(k);
        const double len = d.norm();
        if (len > max_shift) Q.row(k) = P0.row(k) + d * (max_shift / len);
      }
      P.swap(Q);
    }
    for (int k = 0; k < n; ++k) V2.row(loop.vertices[k]).head<2>() = P.row(k);
  }

  // Interior relaxation (neighbour averages, rim fixed) so triangles next to the moved rim do not
  // become slivers; a regular grid interior is a fixed point.
  if (options.rim_smoothing > 0) {
    const EdgeTopology topo = build_edge_topology(F2);
    std::vector<std::vector<int>> nbr(static_cast<size_t>(nv));
    for (int e = 0; e < topo.num_edges(); ++e) {
      nbr[topo.E(e, 0)].push_back(topo.E(e, 1));
      nbr[topo.E(e, 1)].push_back(topo.E(e, 0));
    }
    for (int pass = 0; pass < options.rim_smoothing; ++pass) {
      MatX3d W = V2;
      for (int v = 0; v < nv; ++v) {
        if (rim[v] || nbr[v].empty()) continue;
        Eigen::RowVector3d s = Eigen::RowVector3d::Zero();
        for (int u : nbr[v]) s += V2.row(u);
        W.row(v) = s / static_cast<double>(nbr[v].size());
      }
      V2.swap(W);
    }
  }

  // Poisson problem: K h = M 1 on interior vertices, h = 0 on the rim (K positive semidefinite).
  const Eigen::SparseMatrix<double> K = cotmatrix(V2, F2);
  const Eigen::SparseMatrix<double> M = massmatrix(V2, F2, MassMatrixType::kVoronoi);
  std::vector<int> interior_index(static_cast<size_t>(nv), -1);
  int n_int = 0;
  for (int v = 0; v < nv; ++v) {
    if (!rim[v]) interior_index[v] = n_int++;
  }
  if (n_int == 0) throw InvalidInputError("inflate_mask: the mask has no interior to inflate");
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(K.nonZeros()));
  for (int c = 0; c < K.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, c); it; ++it) {
      const int r = interior_index[it.row()], q = interior_index[it.col()];
      if (r >= 0 && q >= 0) trip.emplace_back(r, q, it.value());
    }
  }
  Eigen::SparseMatrix<double> Kii(n_int, n_int);
  Kii.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd rhs(n_int);
  const Eigen::VectorXd mdiag = M.diagonal();
  for (int v = 0; v < nv; ++v) {
    if (interior_index[v] >= 0) rhs(interior_index[v]) = mdiag(v);
  }
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(Kii);
  if (llt.info() != Eigen::Success) {
    throw SolverError("inflate_mask: the Poisson matrix is not positive definite");
  }
  const Eigen::VectorXd hi = llt.solve(rhs);
  if (llt.info() != Eigen::Success || !hi.allFinite()) {
    throw SolverError("inflate_mask: the Poisson solve failed");
  }
  Eigen::VectorXd zf = Eigen::VectorXd::Zero(nv);
  for (int v = 0; v < nv; ++v) {
    if (interior_index[v] >= 0) zf(v) = std::sqrt(std::max(hi(interior_index[v]), 0.0));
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
