#include "gg/deform/losses/chamfer_loss.h"

#include <cstdint>
#include <utility>

#include <fmt/core.h>
#include <nanoflann.hpp>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/deform/losses/loss_helpers.h"

namespace gg {
namespace {

using RowPoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

using RowPointsF = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

// nanoflann dataset adaptor over a row-major #P by 3 matrix (which must outlive the tree). The
// trees are searched in single precision (half the memory traffic of double, and twice the
// lanes); distances that enter the loss are recomputed in double from the double points.
struct PointCloud {
  const RowPointsF* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(pts->rows()); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*pts)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d));
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, PointCloud, float, std::uint32_t>, PointCloud, 3,
    std::uint32_t>;

constexpr std::size_t kLeafSize = 10;
constexpr std::size_t kQueryGrain = 512;

// For every row of `queries`, the index of its nearest point in `tree` (built over `pointsf`,
// the single-precision copy of `points`) and the squared distance to it in double precision.
// hint: empty, or one index into `points` per query whose distance seeds the search's bound (the
// result is still the nearest point; a good hint, such as the previous iteration's neighbour,
// lets the search skip most of the tree). Each query is independent, so the result does not
// depend on the thread count. Nearest is decided in single precision: between two points whose
// distances agree to about 1e-7 relative the choice may differ from a double search, which
// changes the loss by as little.
void nearest_all(const KdTree& tree, const RowPoints& points, const RowPointsF& pointsf,
                 const RowPoints& queries, const RowPointsF& queriesf,
                 const std::vector<std::uint32_t>& hint, std::vector<std::uint32_t>& idx,
                 std::vector<double>& d2) {
  const std::size_t n = static_cast<std::size_t>(queries.rows());
  const bool hinted = hint.size() == n;
  idx.resize(n);
  d2.resize(n);
  parallel_for(
      n,
      [&](std::size_t b, std::size_t e) {
        const nanoflann::SearchParams params;
        for (std::size_t i = b; i < e; ++i) {
          const float* qf = queriesf.data() + 3 * i;
          float df = 0.0f;
          nanoflann::KNNResultSet<float, std::uint32_t> result(1);
          result.init(&idx[i], &df);
          if (hinted && hint[i] < static_cast<std::uint32_t>(points.rows())) {
            const float* p = pointsf.data() + 3 * std::size_t(hint[i]);
            const float dx = qf[0] - p[0], dy = qf[1] - p[1], dz = qf[2] - p[2];
            result.addPoint(dx * dx + dy * dy + dz * dz, hint[i]);
          }
          tree.findNeighbors(result, qf, params);
          const double* q = queries.data() + 3 * i;
          const double* p = points.data() + 3 * std::size_t(idx[i]);
          const double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
          d2[i] = dx * dx + dy * dy + dz * dz;
        }
      },
      kQueryGrain);
}

}  // namespace

struct ChamferLoss::GuideIndex {
  RowPoints Q;
  RowPointsF Qf;
  PointCloud cloud;
  std::unique_ptr<KdTree> tree;
};

ChamferLoss::ChamferLoss() = default;
ChamferLoss::ChamferLoss(const Eigen::Ref<const MatX3d>& guide_points) {
  set_guide_points(guide_points);
}
ChamferLoss::~ChamferLoss() = default;
ChamferLoss::ChamferLoss(ChamferLoss&&) noexcept = default;
ChamferLoss& ChamferLoss::operator=(ChamferLoss&&) noexcept = default;

void ChamferLoss::set_guide_points(const Eigen::Ref<const MatX3d>& Q) {
  if (Q.rows() == 0) throw InvalidInputError("chamfer_loss: the guide point set is empty");
  if (!Q.allFinite()) throw InvalidInputError("chamfer_loss: guide points contain NaN or Inf");
  // The tree keeps a reference to the adaptor, which points at Q: build them in a heap object so
  // moving the loss does not invalidate either.
  auto g = std::make_unique<GuideIndex>();
  g->Q = Q;
  g->Qf = g->Q.cast<float>();
  g->cloud.pts = &g->Qf;
  g->tree =
      std::make_unique<KdTree>(3, g->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  guide_ = std::move(g);
}

const RowPoints& ChamferLoss::guide_points() const {
  if (!guide_) throw InvalidInputError("chamfer_loss: no guide points set");
  return guide_->Q;
}

void ChamferLoss::set_protected_faces(std::vector<bool> mask) { protected_ = std::move(mask); }

ChamferValue ChamferLoss::evaluate(const Eigen::Ref<const MatX3d>& V,
                                   const Eigen::Ref<const MatX3i>& F, const SurfaceSamples& samples,
                                   const ChamferWeights& w, MatX3d* grad,
                                   ChamferHints* hints) const {
  if (!guide_) throw InvalidInputError("chamfer_loss: no guide points set");
  const Eigen::Index n = samples.face.size();
  if (n == 0) throw InvalidInputError("chamfer_loss: no mesh samples");
  if (samples.bary.rows() != n) {
    throw InvalidInputError("chamfer_loss: samples have different face and barycentric counts");
  }
  if (!protected_.empty() && static_cast<Eigen::Index>(protected_.size()) != F.rows()) {
    throw InvalidInputError(
        fmt::format("chamfer_loss: protected-face mask has {} entries, the "
                    "mesh has {} faces",
                    protected_.size(), F.rows()));
  }
  const RowPoints& Q = guide_->Q;
  const Eigen::Index m = Q.rows();

  RowPoints P(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int f = samples.face(i);
    P.row(i) = samples.bary(i, 0) * V.row(F(f, 0)) + samples.bary(i, 1) * V.row(F(f, 1)) +
               samples.bary(i, 2) * V.row(F(f, 2));
  }

  // Forward: mesh samples -> guide tree.
  static const std::vector<std::uint32_t> kNoHints;
  std::vector<std::uint32_t> nn_fwd, nn_rev;
  std::vector<double> d_fwd, d_rev;
  const RowPointsF Pf = P.cast<float>();
  nearest_all(*guide_->tree, Q, guide_->Qf, P, Pf, hints ? hints->forward : kNoHints, nn_fwd,
              d_fwd);

  // Reverse: guide samples -> tree over the current mesh samples.
  PointCloud mesh_cloud;
  mesh_cloud.pts = &Pf;
  KdTree mesh_tree(3, mesh_cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  nearest_all(mesh_tree, P, Pf, Q, guide_->Qf, hints ? hints->reverse : kNoHints, nn_rev, d_rev);

  ChamferValue out;
  double sum_fwd = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) sum_fwd += d_fwd[static_cast<std::size_t>(i)];
  std::vector<char> skip(static_cast<std::size_t>(m), 0);
  double sum_rev = 0.0;
  for (Eigen::Index j = 0; j < m; ++j) {
    const std::size_t js = static_cast<std::size_t>(j);
    if (!protected_.empty() && protected_[static_cast<std::size_t>(samples.face(nn_rev[js]))]) {
      skip[js] = 1;
      ++out.num_skipped;
      continue;
    }
    sum_rev += d_rev[js];
  }
  out.forward = sum_fwd / static_cast<double>(n);
  if (hints) {
    hints->forward = nn_fwd;
    hints->reverse = nn_rev;
  }
  out.reverse = sum_rev / static_cast<double>(m);

  if (grad) {
    // dE/dP per sample, then through the barycentric weights to the vertices. Both loops are
    // sequential in a fixed order, so the result does not depend on the thread count.
    RowPoints G(n, 3);
    const double cf = 2.0 * w.forward / static_cast<double>(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      G.row(i) = cf * (P.row(i) - Q.row(nn_fwd[static_cast<std::size_t>(i)]));
    }
    const double cr = 2.0 * w.reverse / static_cast<double>(m);
    if (cr != 0.0) {
      for (Eigen::Index j = 0; j < m; ++j) {
        const std::size_t js = static_cast<std::size_t>(j);
        if (skip[js]) continue;
        const Eigen::Index i = nn_rev[js];
        G.row(i) += cr * (P.row(i) - Q.row(j));
      }
    }
    grad->setZero(V.rows(), 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int f = samples.face(i);
      for (int k = 0; k < 3; ++k) grad->row(F(f, k)) += samples.bary(i, k) * G.row(i);
    }
  }
  return out;
}

std::vector<bool> rim_faces(int num_vertices, const Eigen::Ref<const MatX3i>& F,
                            const std::vector<std::vector<int>>& loops, int rings) {
  loss_detail::check_faces(F, num_vertices, "rim_faces");
  if (rings < 0) throw InvalidInputError(fmt::format("rim_faces: negative ring count {}", rings));
  std::vector<bool> mark(static_cast<std::size_t>(num_vertices), false);
  for (const auto& loop : loops) {
    for (int v : loop) {
      if (v < 0 || v >= num_vertices) {
        throw InvalidInputError(
            fmt::format("rim_faces: loop vertex {} out of range (#V = {})", v, num_vertices));
      }
      mark[static_cast<std::size_t>(v)] = true;
    }
  }
  std::vector<bool> faces(static_cast<std::size_t>(F.rows()), false);
  for (int r = 0; r < rings; ++r) {
    // Faces touching a marked vertex, then grow the vertex set by those faces' vertices.
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      if (mark[F(f, 0)] || mark[F(f, 1)] || mark[F(f, 2)])
        faces[static_cast<std::size_t>(f)] = true;
    }
    if (r + 1 == rings) break;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      if (!faces[static_cast<std::size_t>(f)]) continue;
      for (int k = 0; k < 3; ++k) mark[static_cast<std::size_t>(F(f, k))] = true;
    }
  }
  return faces;
}

}  // namespace gg
