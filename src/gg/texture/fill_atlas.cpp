#include "gg/texture/fill_atlas.h"

#include <cstdint>
#include <vector>

#include <Eigen/SparseCholesky>

#include "gg/core/errors.h"
#include "gg/geometry/uniform_laplacian.h"
#include "gg/mesh/connectivity.h"

namespace gg {

std::vector<cv::Vec3d> harmonic_vertex_colors(const TriMesh& mesh, const TexelGeometry& g,
                                              const TexelColors& colors, double* fixed_fraction) {
  const int nv = mesh.num_vertices();
  std::vector<cv::Vec3d> csum(nv, cv::Vec3d(0, 0, 0));
  std::vector<double> wpaint(nv, 0.0), wall(nv, 0.0);
  cv::Vec3d mean(0, 0, 0);
  double mean_w = 0;
  for (std::size_t k = 0; k < g.texels.size(); ++k) {
    const int f = g.face[g.texels[k]];
    const bool p = colors.painted(k);
    const cv::Vec3d c = p ? colors.color(k) : cv::Vec3d(0, 0, 0);
    if (p) {
      mean += c;
      mean_w += 1;
    }
    for (int j = 0; j < 3; ++j) {
      const int v = mesh.F(f, j);
      const double w = g.bary(k, j);
      wall[v] += w;
      if (p) {
        wpaint[v] += w;
        csum[v] += w * c;
      }
    }
  }
  mean = mean_w > 0 ? mean / mean_w : cv::Vec3d(128, 128, 128);

  std::vector<int> fixed_idx(nv, -1), free_idx(nv, -1);
  int nfixed = 0, nfree = 0;
  for (int v = 0; v < nv; ++v) {
    if (wall[v] > 0 && wpaint[v] >= 0.5 * wall[v]) fixed_idx[v] = nfixed++;
    else free_idx[v] = nfree++;
  }
  std::vector<cv::Vec3d> out(nv, mean);
  for (int v = 0; v < nv; ++v)
    if (fixed_idx[v] >= 0) out[v] = csum[v] / wpaint[v];
  if (fixed_fraction) *fixed_fraction = nv > 0 ? double(nfixed) / nv : 0.0;
  if (nfree == 0 || nfixed == 0) return out;

  // Free vertices of a component without any fixed vertex would make the system singular: give
  // them the mean colour and leave them out.
  const Components cc = build_connectivity(mesh.F, nv).edge_components;
  const Eigen::VectorXi& comp = cc.vertex_component;
  const int ncomp = cc.count;
  std::vector<char> has_fixed(ncomp, 0);
  for (int v = 0; v < nv; ++v)
    if (fixed_idx[v] >= 0 && comp[v] >= 0) has_fixed[comp[v]] = 1;
  nfree = 0;
  for (int v = 0; v < nv; ++v) {
    free_idx[v] = -1;
    if (fixed_idx[v] < 0 && comp[v] >= 0 && has_fixed[comp[v]]) free_idx[v] = nfree++;
  }
  if (nfree == 0) return out;

  const Eigen::SparseMatrix<double> L = uniform_laplacian(mesh.V, mesh.F);
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nfree, 3);
  for (int col = 0; col < L.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, col); it; ++it) {
      const int r = int(it.row()), c = int(it.col());
      if (free_idx[r] < 0) continue;
      if (free_idx[c] >= 0) trip.emplace_back(free_idx[r], free_idx[c], it.value());
      else  // fixed, or in a component without constraints (at the mean colour)
        for (int j = 0; j < 3; ++j) rhs(free_idx[r], j) -= it.value() * out[c][j];
    }
  }
  Eigen::SparseMatrix<double> A(nfree, nfree);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success)
    throw SolverError("texture: harmonic fill: the Laplacian could not be factored");
  const Eigen::MatrixXd X = solver.solve(rhs);
  for (int v = 0; v < nv; ++v)
    if (free_idx[v] >= 0)
      for (int j = 0; j < 3; ++j) out[v][j] = X(free_idx[v], j);
  return out;
}

void pad_atlas(cv::Mat* atlas, cv::Mat* filled, int iterations) {
  if (atlas->type() != CV_8UC3 || filled->type() != CV_8U || atlas->size() != filled->size())
    throw InvalidInputError("pad_atlas: need an 8-bit BGR atlas and an 8-bit mask of its size");
  const int W = atlas->cols, H = atlas->rows;
  // A frontier sweep: after a pass, every unfilled texel with a filled neighbour touches a texel
  // that pass filled (the others were filled by it), so each pass only looks at the neighbours of
  // the previous one. Values are computed from the state before the pass and written after it,
  // as a full scan would: the result is the same, at a cost proportional to the texels padded
  // (the painter pads a whole view, hundreds of passes over a mostly finished image).
  std::vector<std::uint8_t> queued(std::size_t(W) * H, 0);
  std::vector<int> candidates, frontier;
  std::vector<cv::Vec3b> values;
  auto queue_neighbours = [&](int x, int y) {
    for (int dy = -1; dy <= 1; ++dy) {
      const int yy = y + dy;
      if (yy < 0 || yy >= H) continue;
      const uchar* mm = filled->ptr<uchar>(yy);
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx;
        if (xx < 0 || xx >= W || mm[xx]) continue;
        std::uint8_t& q = queued[std::size_t(yy) * W + xx];
        if (!q) {
          q = 1;
          candidates.push_back(yy * W + xx);
        }
      }
    }
  };
  // First pass: every unfilled texel next to a filled one.
  for (int y = 0; y < H && iterations > 0; ++y) {
    const uchar* m = filled->ptr<uchar>(y);
    for (int x = 0; x < W; ++x)
      if (m[x]) queue_neighbours(x, y);
  }
  for (int it = 0; it < iterations && !candidates.empty(); ++it) {
    frontier.clear();
    values.clear();
    for (const int c : candidates) {
      const int x = c % W, y = c / W;
      queued[std::size_t(c)] = 0;
      int cnt = 0;
      cv::Vec3i s(0, 0, 0);
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= H) continue;
        const uchar* mm = filled->ptr<uchar>(yy);
        const cv::Vec3b* aa = atlas->ptr<cv::Vec3b>(yy);
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= W || !mm[xx]) continue;
          s += cv::Vec3i(aa[xx]);
          ++cnt;
        }
      }
      if (cnt == 0) continue;
      frontier.push_back(c);
      values.emplace_back(cv::saturate_cast<uchar>((s[0] + cnt / 2) / cnt),
                          cv::saturate_cast<uchar>((s[1] + cnt / 2) / cnt),
                          cv::saturate_cast<uchar>((s[2] + cnt / 2) / cnt));
    }
    for (std::size_t i = 0; i < frontier.size(); ++i) {
      const int x = frontier[i] % W, y = frontier[i] / W;
      atlas->at<cv::Vec3b>(y, x) = values[i];
      filled->at<uchar>(y, x) = 255;
    }
    candidates.clear();
    for (const int c : frontier) queue_neighbours(c % W, c / W);
  }
}

}  // namespace gg
