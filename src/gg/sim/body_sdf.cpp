#include <Eigen/Geometry>

#include "gg/sim/body_sdf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/geometry/bvh.h"
#include "gg/geometry/closest_on_triangle.h"
#include "gg/mesh/connectivity.h"

namespace gg::sim {
namespace {

using Vec3 = Eigen::Vector3d;

// Angle-weighted pseudonormals (Baerentzen and Aanaes 2005) of faces, vertices and edges.
struct Pseudonormals {
  std::vector<Vec3> face, vertex;
  std::vector<std::array<Vec3, 3>> edge;  // per face, edge k = corners k, k+1

  Pseudonormals(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F) {
    face.resize(F.rows());
    vertex.assign(V.rows(), Vec3::Zero());
    edge.resize(F.rows());
    for (int f = 0; f < F.rows(); ++f) {
      const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      Vec3 n = (b - a).cross(c - a);
      const double len = n.norm();
      face[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
      const Vec3 p[3] = {a, b, c};
      for (int k = 0; k < 3; ++k) {
        const Vec3 u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
        const double nu = u.norm(), nw = w.norm();
        if (nu <= 0 || nw <= 0) continue;
        const double ang = std::acos(std::clamp(u.dot(w) / (nu * nw), -1.0, 1.0));
        vertex[F(f, k)] += ang * face[f];
      }
    }
    const Connectivity topo = build_connectivity(F);
    for (int e = 0; e < topo.num_edges(); ++e) {
      Vec3 n = Vec3::Zero();
      for (int i = topo.edge_face_start[e]; i < topo.edge_face_start[e + 1]; ++i) {
        n += face[topo.edge_faces[i]];
      }
      for (int i = topo.edge_face_start[e]; i < topo.edge_face_start[e + 1]; ++i) {
        edge[topo.edge_faces[i]][topo.edge_corners[i]] = n;
      }
    }
  }

  const Vec3& at(int f, int region) const {
    if (region == 0) return face[f];
    return region <= 3 ? vertex_of(f, region - 1) : edge[f][region - 4];
  }
  const Vec3& vertex_of(int f, int k) const { return vertex[(*F_)(f, k)]; }
  const MatX3i* F_ = nullptr;
};

double signed_from(const Vec3& p, const Vec3& q, const Vec3& n) {
  const double d = (p - q).norm();
  return (p - q).dot(n) < 0 ? -d : d;
}

}  // namespace

void BodySdf::place_grid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const BodySdfOptions& options) {
  h_ = options.cell;
  // Keep the grid under ~16M points: a body in the wrong unit would otherwise exhaust memory.
  while (((hi - lo) / h_).array().ceil().prod() > 16e6) h_ *= 2;
  origin_ = lo - Vec3::Constant(options.padding_cells * h_);
  for (int k = 0; k < 3; ++k) {
    dims_(k) = static_cast<int>(std::ceil((hi(k) - lo(k)) / h_)) + 2 * options.padding_cells + 1;
  }
}

BodySdf::BodySdf(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                 const BodySdfOptions& options) {
  if (V.rows() == 0 || F.rows() == 0) throw InvalidInputError("body mesh is empty");
  if (!(options.cell > 0)) throw InvalidInputError("body distance grid: cell size must be > 0");
  const MatX3i Fc = F;
  Pseudonormals pn(V, F);
  pn.F_ = &Fc;
  const TriangleBvh bvh(V, F, 4);
  place_grid(V.colwise().minCoeff().transpose(), V.colwise().maxCoeff().transpose(), options);
  const auto& nodes = bvh.nodes();
  const auto& order = bvh.face_order();
  // Exact signed distance with an upper bound on |d| that prunes the tree.
  auto exact = [&](const Vec3& p, double bound, std::vector<int>& stack) {
    double best = bound * bound;
    int best_f = -1, best_region = 0;
    Vec3 best_q = p;
    stack.clear();
    stack.push_back(0);
    while (!stack.empty()) {
      const BvhNode& n = nodes[stack.back()];
      stack.pop_back();
      if (n.box.squaredExteriorDistance(p) > best) continue;
      if (n.is_leaf()) {
        for (int i = n.begin; i < n.end; ++i) {
          const int f = order[i];
          int region;
          const Vec3 q =
              closest_on_triangle(p, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)), region);
          const double d2 = (p - q).squaredNorm();
          if (d2 <= best) best = d2, best_f = f, best_region = region, best_q = q;
        }
      } else {
        const double dl = nodes[n.left].box.squaredExteriorDistance(p);
        const double dr = nodes[n.right].box.squaredExteriorDistance(p);
        stack.push_back(dl < dr ? n.right : n.left);
        stack.push_back(dl < dr ? n.left : n.right);
      }
    }
    if (best_f < 0) return std::numeric_limits<double>::quiet_NaN();  // bound was too tight
    return signed_from(p, best_q, pn.at(best_f, best_region));
  };
  // Fills a grid (origin o, spacing hh, dims dd) row by row along x; each point starts from the
  // previous point's |d| plus one spacing as its bound (distance is 1-Lipschitz). `coarse`, when
  // given, supplies the value of points far from the surface.
  auto fill = [&](const Vec3& o, double hh, const Eigen::Vector3i& dd, std::vector<float>& out,
                  const BodySdf* coarse) {
    out.assign(static_cast<std::size_t>(dd.prod()), 0.f);
    const double far = options.exact_band_cells * h_ + (coarse ? coarse->h_ : 0.0);
    parallel_for(
        static_cast<std::size_t>(dd(1)) * dd(2),
        [&](std::size_t r0, std::size_t r1) {
          std::vector<int> stack;
          for (std::size_t r = r0; r < r1; ++r) {
            const int y = static_cast<int>(r % dd(1)), z = static_cast<int>(r / dd(1));
            double bound = std::numeric_limits<double>::infinity();
            for (int x = 0; x < dd(0); ++x) {
              const Vec3 p = o + hh * Vec3(x, y, z);
              double d;
              if (coarse && std::abs(d = coarse->distance(p)) > far) {
                bound = std::numeric_limits<double>::infinity();
              } else {
                d = exact(p, bound, stack);
                if (std::isnan(d)) d = exact(p, std::numeric_limits<double>::infinity(), stack);
                bound = std::abs(d) + hh * 1.000001;
              }
              out[(static_cast<std::size_t>(z) * dd(1) + y) * dd(0) + x] = static_cast<float>(d);
            }
          }
        },
        1);
  };
  BodySdf coarse;
  coarse.h_ = 4 * h_;
  coarse.origin_ = origin_;
  for (int k = 0; k < 3; ++k) coarse.dims_(k) = (dims_(k) - 1 + 3) / 4 + 1;
  fill(coarse.origin_, coarse.h_, coarse.dims_, coarse.values_, nullptr);
  fill(origin_, h_, dims_, values_, &coarse);
}

BodySdf BodySdf::from_field(const std::function<double(const Eigen::Vector3d&)>& field,
                            const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                            const BodySdfOptions& options) {
  if (!(options.cell > 0)) throw InvalidInputError("body distance grid: cell size must be > 0");
  if (!((hi - lo).array() > 0).all() || !lo.allFinite() || !hi.allFinite())
    throw InvalidInputError("body distance grid: the box is empty");
  BodySdf s;
  s.place_grid(lo, hi, options);
  s.values_.assign(static_cast<std::size_t>(s.dims_.prod()), 0.f);
  parallel_for(static_cast<std::size_t>(s.dims_(1)) * s.dims_(2), [&](std::size_t r0, std::size_t r1) {
    for (std::size_t r = r0; r < r1; ++r) {
      const int y = static_cast<int>(r % s.dims_(1)), z = static_cast<int>(r / s.dims_(1));
      for (int x = 0; x < s.dims_(0); ++x)
        s.values_[r * s.dims_(0) + x] = static_cast<float>(field(s.origin_ + s.h_ * Vec3(x, y, z)));
    }
  });
  return s;
}

double BodySdf::distance(const Eigen::Vector3d& p, Eigen::Vector3d* grad) const {
  if (values_.empty()) {
    if (grad) grad->setZero();
    return std::numeric_limits<double>::infinity();
  }
  Vec3 g = (p - origin_) / h_;
  Vec3 outside = Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    const double hi = dims_(k) - 1;
    if (g(k) < 0) outside(k) = g(k), g(k) = 0;
    if (g(k) > hi) outside(k) = g(k) - hi, g(k) = hi;
  }
  int i[3];
  double t[3];
  for (int k = 0; k < 3; ++k) {
    i[k] = std::min(static_cast<int>(g(k)), dims_(k) - 2);
    t[k] = g(k) - i[k];
  }
  auto at = [&](int dx, int dy, int dz) {
    return static_cast<double>(
        values_[(static_cast<std::size_t>(i[2] + dz) * dims_(1) + (i[1] + dy)) * dims_(0) +
                (i[0] + dx)]);
  };
  const double c000 = at(0, 0, 0), c100 = at(1, 0, 0), c010 = at(0, 1, 0), c110 = at(1, 1, 0);
  const double c001 = at(0, 0, 1), c101 = at(1, 0, 1), c011 = at(0, 1, 1), c111 = at(1, 1, 1);
  const double c00 = c000 + t[0] * (c100 - c000), c10 = c010 + t[0] * (c110 - c010);
  const double c01 = c001 + t[0] * (c101 - c001), c11 = c011 + t[0] * (c111 - c011);
  const double c0 = c00 + t[1] * (c10 - c00), c1 = c01 + t[1] * (c11 - c01);
  double d = c0 + t[2] * (c1 - c0);
  const double out = outside.norm() * h_;
  if (grad) {
    if (out > 0) {
      *grad = outside.normalized();
    } else {
      const double gx0 = (c100 - c000) + t[1] * ((c110 - c010) - (c100 - c000));
      const double gx1 = (c101 - c001) + t[1] * ((c111 - c011) - (c101 - c001));
      const double gy0 = (c10 - c00), gy1 = (c11 - c01);
      (*grad)(0) = (gx0 + t[2] * (gx1 - gx0)) / h_;
      (*grad)(1) = (gy0 + t[2] * (gy1 - gy0)) / h_;
      (*grad)(2) = (c1 - c0) / h_;
    }
  }
  return d + out;
}

double signed_distance_brute_force(const Eigen::Ref<const MatX3d>& V,
                                   const Eigen::Ref<const MatX3i>& F, const Eigen::Vector3d& p) {
  const MatX3i Fc = F;
  Pseudonormals pn(V, F);
  pn.F_ = &Fc;
  double best = std::numeric_limits<double>::infinity();
  double result = best;
  for (int f = 0; f < F.rows(); ++f) {
    int region;
    const Vec3 q = closest_on_triangle(p, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)), region);
    const double d2 = (p - q).squaredNorm();
    if (d2 < best) best = d2, result = signed_from(p, q, pn.at(f, region));
  }
  return result;
}

}  // namespace gg::sim
