#include "gg/deform/coarse_start.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <nanoflann.hpp>

#include "gg/core/parallel.h"
#include "gg/geometry/closest_on_triangle.h"
#include "gg/geometry/face_normals.h"
#include "gg/geometry/vertex_normals.h"

namespace gg {

std::vector<Eigen::Matrix3d> face_affine_maps(const Eigen::Ref<const MatX3d>& C, const Eigen::Ref<const MatX3d>& D,
                                              const Eigen::Ref<const MatX3i>& CF) {
  std::vector<Eigen::Matrix3d> maps(std::size_t(CF.rows()), Eigen::Matrix3d::Identity());
  for (Eigen::Index f = 0; f < CF.rows(); ++f) {
    auto frame = [&](const Eigen::Ref<const MatX3d>& P) {
      const Eigen::Vector3d p0 = P.row(CF(f, 0)).transpose();
      const Eigen::Vector3d e1 = P.row(CF(f, 1)).transpose() - p0, e2 = P.row(CF(f, 2)).transpose() - p0;
      // The third column has length sqrt(2 area), so that the normal is scaled like the
      // in-plane directions under a similarity.
      const Eigen::Vector3d n = e1.cross(e2);
      Eigen::Matrix3d m;
      m << e1, e2, n / std::sqrt(n.norm());
      return m;
    };
    const Eigen::Matrix3d R = frame(C), Dm = frame(D);
    if (!R.allFinite() || !Dm.allFinite() || std::abs(R.determinant()) < 1e-300) continue;
    const Eigen::Matrix3d M = Dm * R.inverse();
    if (M.allFinite()) maps[std::size_t(f)] = M;
  }
  return maps;
}

MatX3d carry_through_coarse(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                            const Eigen::Ref<const MatX3d>& C, const Eigen::Ref<const MatX3i>& CF,
                            const Eigen::Ref<const MatX3d>& D) {
  const std::vector<Eigen::Matrix3d> maps = face_affine_maps(C, D, CF);
  MatX3d cc(CF.rows(), 3);
  for (Eigen::Index f = 0; f < CF.rows(); ++f) cc.row(f) = (C.row(CF(f, 0)) + C.row(CF(f, 1)) + C.row(CF(f, 2))) / 3.0;
  const MatX3d cn = face_normals(C, CF);
  const MatX3d vn = vertex_normals(V, F);
  using Tree = nanoflann::KDTreeEigenMatrixAdaptor<MatX3d, 3, nanoflann::metric_L2_Simple>;
  const Tree tree(3, std::cref(cc), 16);
  constexpr std::size_t kCandidates = 8;
  const std::size_t k = std::min<std::size_t>(kCandidates, std::size_t(CF.rows()));
  MatX3d X(V.rows(), 3);
  parallel_for(std::size_t(V.rows()), [&](std::size_t b, std::size_t e) {
    std::vector<Eigen::Index> idx(k);
    std::vector<double> d2(k);
    for (std::size_t v = b; v < e; ++v) {
      const Eigen::Vector3d p = V.row(Eigen::Index(v)).transpose();
      const std::size_t found = tree.index->knnSearch(p.data(), k, idx.data(), d2.data());
      int best = -1;
      double best_d2 = std::numeric_limits<double>::infinity();
      Eigen::Vector3d best_q = p;
      for (int pass = 0; pass < 2 && best < 0; ++pass) {
        for (std::size_t i = 0; i < found; ++i) {
          const Eigen::Index g = idx[i];
          if (pass == 0 && cn.row(g).dot(vn.row(Eigen::Index(v))) < 0.35) continue;
          int region;
          const Eigen::Vector3d q = closest_on_triangle(p, C.row(CF(g, 0)), C.row(CF(g, 1)), C.row(CF(g, 2)), region);
          if ((q - p).squaredNorm() < best_d2) best = int(g), best_d2 = (q - p).squaredNorm(), best_q = q;
        }
      }
      // Barycentric coordinates of q in the rest face, then the same point of the deformed face.
      const Eigen::Vector3d a = C.row(CF(best, 0)), u = C.row(CF(best, 1)).transpose() - a,
                            w = C.row(CF(best, 2)).transpose() - a, r = best_q - a;
      const double uu = u.dot(u), uw = u.dot(w), ww = w.dot(w), det = uu * ww - uw * uw;
      const double s = det > 0 ? (ww * r.dot(u) - uw * r.dot(w)) / det : 0.0;
      const double t = det > 0 ? (uu * r.dot(w) - uw * r.dot(u)) / det : 0.0;
      X.row(Eigen::Index(v)) = (1.0 - s - t) * D.row(CF(best, 0)) + s * D.row(CF(best, 1)) + t * D.row(CF(best, 2)) +
                               (maps[std::size_t(best)] * (p - best_q)).transpose();
    }
  }, 1024);
  return X;
}

Eigen::MatrixXd face_jacobians(const Eigen::Ref<const MatX3d>& R, const Eigen::Ref<const MatX3d>& D,
                               const Eigen::Ref<const MatX3i>& F) {
  const std::vector<Eigen::Matrix3d> maps = face_affine_maps(R, D, F);
  Eigen::MatrixXd J(3 * F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) J.block(3 * f, 0, 3, 3) = maps[std::size_t(f)].transpose();
  return J;
}

}  // namespace gg
