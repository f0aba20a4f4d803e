#include "gg/body/fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <array>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <nanoflann.hpp>

#include "gg/body/joint_limits.h"
#include "gg/body/lbs.h"
#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/geometry/vertex_normals.h"
#include "gg/mesh/boundary_loops.h"

namespace gg::body {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

// Nearest body vertex of each garment vertex (nanoflann KD-tree over the body's vertices).
class NearestVertex {
 public:
  explicit NearestVertex(const MatX3d& V) : P_(V) {
    tree_ = std::make_unique<Tree>(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree_->buildIndex();
  }
  std::size_t kdtree_get_point_count() const { return std::size_t(P_.rows()); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return P_(Eigen::Index(i), Eigen::Index(d)); }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
  std::vector<int> query(const MatX3d& Q) const {
    std::vector<int> out(static_cast<size_t>(Q.rows()));
    parallel_for(std::size_t(Q.rows()), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const double q[3] = {Q(Eigen::Index(i), 0), Q(Eigen::Index(i), 1), Q(Eigen::Index(i), 2)};
        std::uint32_t idx = 0;
        double dist = 0;
        nanoflann::KNNResultSet<double, std::uint32_t> rs(1);
        rs.init(&idx, &dist);
        tree_->findNeighbors(rs, q, nanoflann::SearchParams());
        out[i] = static_cast<int>(idx);
      }
    }, 256);
    return out;
  }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<
      nanoflann::L2_Simple_Adaptor<double, NearestVertex, double, std::uint32_t>, NearestVertex, 3, std::uint32_t>;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> P_;
  std::unique_ptr<Tree> tree_;
};

struct Correspondence {
  std::vector<int> idx;  // #G nearest body vertex
  MatX3d n;              // #G its normal
};

Correspondence correspond(const MatX3d& W, const MatX3i& F, const MatX3d& G) {
  Correspondence c;
  c.idx = NearestVertex(W).query(G);
  const MatX3d N = vertex_normals(W, F);
  c.n.resize(G.rows(), 3);
  for (Eigen::Index g = 0; g < G.rows(); ++g) c.n.row(g) = N.row(c.idx[static_cast<size_t>(g)]);
  return c;
}

VectorXd signed_distances(const MatX3d& W, const Correspondence& c, const MatX3d& G) {
  VectorXd d(G.rows());
  for (Eigen::Index g = 0; g < G.rows(); ++g) {
    d[g] = (G.row(g) - W.row(c.idx[static_cast<size_t>(g)])).dot(c.n.row(g));
  }
  return d;
}

FitMeasure measure(const VectorXd& sd) {
  FitMeasure m;
  if (sd.size() == 0) return m;
  std::vector<double> a(static_cast<size_t>(sd.size()));
  for (Eigen::Index i = 0; i < sd.size(); ++i) a[static_cast<size_t>(i)] = std::abs(sd[i]);
  std::sort(a.begin(), a.end());
  double s = 0;
  for (double v : a) s += v;
  m.mean_distance = s / static_cast<double>(a.size());
  m.median_distance = a[a.size() / 2];
  m.p90_distance = a[static_cast<size_t>(0.9 * static_cast<double>(a.size() - 1))];
  m.penetrating = static_cast<int>((sd.array() < 0).count());
  m.penetrating_fraction = static_cast<double>(m.penetrating) / static_cast<double>(sd.size());
  return m;
}

// Unknowns: x = [log s, rotation vector (3), t (3), shape (S), 3 per fitted joint].
class Problem {
 public:
  Problem(const PosableBody& body, const MatX3d& G, const FitOptions& o)
      : body_(body), G_(G), o_(o), joints_(body.fit_joints()) {
    S_ = static_cast<int>(body.shape_start().size());
    x0_ = VectorXd::Zero(7 + S_ + 3 * static_cast<int>(joints_.size()));
    x0_.segment(7, S_) = body.shape_start();
    scale_ = body.shape_scale();
    lo_ = body.shape_min();
    hi_ = body.shape_max();
    const int P = 3 * static_cast<int>(joints_.size());
    pose_weight_.resize(P);
    pose_lo_.resize(P);
    pose_hi_.resize(P);
    for (size_t k = 0; k < joints_.size(); ++k) {
      const JointLimit l =
          o.joint_limits ? joint_limit(body.skeleton().names[static_cast<size_t>(joints_[k])]) : JointLimit{};
      pose_weight_.segment<3>(3 * static_cast<int>(k)).setConstant(o.pose_prior * l.prior_weight);
      pose_lo_.segment<3>(3 * static_cast<int>(k)) = l.lo;
      pose_hi_.segment<3>(3 * static_cast<int>(k)) = l.hi;
    }
  }
  int size() const { return static_cast<int>(x0_.size()); }
  int shape_begin() const { return 7; }
  int pose_begin() const { return 7 + S_; }
  const VectorXd& x0() const { return x0_; }

  std::vector<Vector3d> pose(const VectorXd& x) const {
    std::vector<Vector3d> p(static_cast<size_t>(body_.skeleton().num_joints()), Vector3d::Zero());
    for (size_t k = 0; k < joints_.size(); ++k) {
      p[static_cast<size_t>(joints_[k])] = x.segment<3>(pose_begin() + 3 * static_cast<int>(k));
    }
    return p;
  }
  const MatX3d& rest(const VectorXd& x) const {
    // The body's own vertices depend on shape and pose only; rigid unknowns reuse them.
    const VectorXd key = x.tail(x.size() - 7);
    if (!cache_valid_ || cache_key_.size() != key.size() || cache_key_ != key) {
      cache_ = body_.vertices(x.segment(7, S_), pose(x));
      cache_key_ = key;
      cache_valid_ = true;
    }
    return cache_;
  }
  MatX3d world(const VectorXd& x) const { return to_world(x, rest(x)); }
  // Rest-frame points P (#P by 3) placed by the rigid unknowns of x.
  MatX3d to_world(const VectorXd& x, const MatX3d& P) const {
    const double s = std::exp(x[0]);
    const Eigen::Matrix3d R = rodrigues(x.segment<3>(1));
    MatX3d W = (s * P * R.transpose()).eval();
    Vector3d t = x.segment<3>(4);
    if (anchored_) t -= s * R * anchor_;
    W.rowwise() += t.transpose();
    return W;
  }

  // The sleeve term: each sleeve opening's centre should lie on its arm's axis, the polyline
  // shoulder -> elbow -> wrist -> end of the hand (the wrist-to-elbow direction, 35% of the
  // forearm further: the hand reaches a cuff the wrist stops short of).
  struct Arm {
    std::array<Vector3d, 2> targets;  // the opening's centre and a point inside along the sleeve
    int shoulder, elbow, wrist;
  };
  void set_sleeves(std::vector<Arm> arms) { arms_ = std::move(arms); }
  const std::vector<Arm>& arms() const { return arms_; }
  void use_sleeves(bool on) { sleeves_on_ = on && !arms_.empty() && o_.sleeve_weight > 0; }
  std::vector<Vector3d> arm_axis(const MatX3d& Jw, const Arm& a) const {
    const Vector3d sh = Jw.row(a.shoulder), el = Jw.row(a.elbow), wr = Jw.row(a.wrist);
    return {sh, el, wr, wr + 0.35 * (wr - el)};
  }
  // 6 residuals per arm: each target minus its closest point on the arm's axis.
  VectorXd sleeve_residuals(const VectorXd& x) const {
    VectorXd r = VectorXd::Zero(6 * static_cast<Eigen::Index>(arms_.size()));
    if (arms_.empty()) return r;
    const MatX3d Jw = to_world(x, body_.joints(x.segment(7, S_), pose(x)));
    for (size_t k = 0; k < arms_.size(); ++k) {
      const auto axis = arm_axis(Jw, arms_[k]);
      for (int t = 0; t < 2; ++t) {
        Vector3d q;
        distance_to_polyline(arms_[k].targets[static_cast<size_t>(t)], axis, &q);
        r.segment<3>(6 * static_cast<Eigen::Index>(k) + 3 * t) = arms_[k].targets[static_cast<size_t>(t)] - q;
      }
    }
    return r;
  }
  double sleeve_energy(const VectorXd& x) const {
    return sleeves_on_ ? o_.sleeve_weight * sleeve_residuals(x).squaredNorm() : 0.0;
  }
  // From now on the translation unknowns are where the rest-frame point `a` lands, so a change of
  // scale scales the body about that point (e.g. its shoulders) instead of about its soles.
  void anchor(VectorXd& x, const Vector3d& a) {
    x.segment<3>(4) += std::exp(x[0]) * rodrigues(x.segment<3>(1)) * a;
    anchor_ = a;
    anchored_ = true;
  }
  void unanchor(VectorXd& x) {
    if (!anchored_) return;
    x.segment<3>(4) -= std::exp(x[0]) * rodrigues(x.segment<3>(1)) * anchor_;
    anchored_ = false;
  }
  void clamp(VectorXd& x) const {
    x[0] = std::clamp(x[0], log_scale_lo_, log_scale_hi_);
    for (int k = 0; k < S_; ++k) x[7 + k] = std::clamp(x[7 + k], lo_[k], hi_[k]);
    for (Eigen::Index k = 0; k < pose_lo_.size(); ++k) {
      x[pose_begin() + k] = std::clamp(x[pose_begin() + k], pose_lo_[k], pose_hi_[k]);
    }
  }
  // Bounds of log(scale) from the height bounds and the body's own height.
  void set_scale_bounds(double body_height) {
    if (!(body_height > 0)) return;
    log_scale_lo_ = std::log(o_.min_height / body_height);
    log_scale_hi_ = std::log(o_.max_height / body_height);
    if (log_scale_lo_ > 0) log_scale_lo_ = 0;  // a body taller than the bounds keeps its size
    if (log_scale_hi_ < 0) log_scale_hi_ = 0;
  }
  double prior(const VectorXd& x) const {
    double e = o_.scale_prior * x[0] * x[0];
    if (S_ > 0) e += o_.shape_prior * ((x.segment(7, S_) - x0_.segment(7, S_)).cwiseQuotient(scale_)).squaredNorm();
    e += (pose_weight_.array() * x.tail(x.size() - pose_begin()).array().square()).sum();
    return e;
  }
  double robust(double r) const {
    const double c2 = o_.robust_scale * o_.robust_scale;
    return c2 * r * r / (r * r + c2);
  }
  double data_energy(const VectorXd& r, bool penetration) const {
    double e = 0;
    for (Eigen::Index g = 0; g < r.size(); ++g) {
      e += robust(r[g]);
      if (penetration && r[g] < 0) e += o_.penetration_weight * r[g] * r[g];
    }
    return e / static_cast<double>(r.size());
  }
  // Energy at x with correspondences found at x.
  double energy(const VectorXd& x, bool penetration, Correspondence* corr = nullptr, VectorXd* res = nullptr) const {
    const MatX3d W = world(x);
    Correspondence c = correspond(W, body_.faces(), G_);
    const VectorXd r = (signed_distances(W, c, G_).array() - o_.margin).matrix();
    const double e = data_energy(r, penetration) + prior(x) + sleeve_energy(x);
    if (corr) *corr = std::move(c);
    if (res) *res = r;
    return e;
  }

  // One Levenberg-Marquardt step over the `active` unknowns with correspondences fixed at x.
  // Returns false when no step lowers the energy.
  bool step(VectorXd& x, double& E, double& mu, const std::vector<int>& active, bool penetration) const {
    Correspondence c;
    VectorXd r;
    energy(x, penetration, &c, &r);
    const MatX3d W = world(x);
    const auto n = r.size();
    const int m = static_cast<int>(active.size());
    // Per-vertex weights: IRLS of the robust term (+ the penetration term where inside).
    VectorXd w(n);
    const double c2 = o_.robust_scale * o_.robust_scale;
    for (Eigen::Index g = 0; g < n; ++g) {
      w[g] = c2 * c2 / ((r[g] * r[g] + c2) * (r[g] * r[g] + c2));
      if (penetration && r[g] < 0) w[g] += o_.penetration_weight;
      w[g] /= static_cast<double>(n);
    }
    // Jacobians of the residuals (and of the sleeve residuals, Gauss-Newton too) by forward
    // differences of the body model.
    const VectorXd rs = sleeves_on_ ? sleeve_residuals(x) : VectorXd();
    Eigen::MatrixXd J(n, m), Js(rs.size(), m);
    for (int k = 0; k < m; ++k) {
      VectorXd xh = x;
      const double h = 1e-5;
      xh[active[static_cast<size_t>(k)]] += h;
      const MatX3d Wh = world(xh);
      for (Eigen::Index g = 0; g < n; ++g) {
        const int b = c.idx[static_cast<size_t>(g)];
        J(g, k) = -(Wh.row(b) - W.row(b)).dot(c.n.row(g)) / h;
      }
      if (sleeves_on_) Js.col(k) = (sleeve_residuals(xh) - rs) / h;
    }
    Eigen::MatrixXd H = J.transpose() * w.asDiagonal() * J;
    VectorXd grad = J.transpose() * (w.array() * r.array()).matrix();
    if (sleeves_on_) {
      H += o_.sleeve_weight * Js.transpose() * Js;
      grad += o_.sleeve_weight * Js.transpose() * rs;
    }
    // Priors (quadratic, exact).
    for (int k = 0; k < m; ++k) {
      const int i = active[static_cast<size_t>(k)];
      double wk = 0, gk = 0;
      if (i == 0) {
        wk = o_.scale_prior;
        gk = wk * x[0];
      } else if (i >= 7 && i < 7 + S_) {
        wk = o_.shape_prior / (scale_[i - 7] * scale_[i - 7]);
        gk = wk * (x[i] - x0_[i]);
      } else if (i >= pose_begin()) {
        wk = pose_weight_[i - pose_begin()];
        gk = wk * x[i];
      }
      H(k, k) += wk;
      grad[k] += gk;
    }
    for (int tries = 0; tries < 8; ++tries) {
      Eigen::MatrixXd A = H;
      A.diagonal() += mu * H.diagonal() + VectorXd::Constant(m, 1e-12);
      const VectorXd d = A.ldlt().solve(-grad);
      VectorXd xn = x;
      for (int k = 0; k < m; ++k) xn[active[static_cast<size_t>(k)]] += d[k];
      clamp(xn);
      const double En = energy(xn, penetration);
      if (std::isfinite(En) && En < E) {
        x = xn;
        E = En;
        mu = std::max(mu / 3, 1e-6);
        return true;
      }
      mu *= 4;
    }
    return false;
  }

  const PosableBody& body_;
  const MatX3d& G_;
  const FitOptions& o_;
  std::vector<int> joints_;
  int S_ = 0;
  VectorXd x0_, scale_, lo_, hi_;
  VectorXd pose_weight_, pose_lo_, pose_hi_;  // per pose unknown: prior weight and bounds (joint_limits.h)
  double log_scale_lo_ = -1e9, log_scale_hi_ = 1e9;
  Vector3d anchor_ = Vector3d::Zero();
  bool anchored_ = false;
  std::vector<Arm> arms_;
  bool sleeves_on_ = false;
  mutable MatX3d cache_;
  mutable VectorXd cache_key_;
  mutable bool cache_valid_ = false;
};

// Where a garment is worn, from its openings: a top or a dress hangs from the shoulders (its
// highest opening, the neck, is much narrower than the garment just below it); a skirt or
// trousers sit at the waist (the highest opening spans the garment's top). Closed meshes or
// garments without faces are ambiguous: both placements are tried.
enum class WornAt { shoulders, waist, unknown };

WornAt worn_at(const MatX3d& G, const MatX3i& F) {
  if (F.rows() == 0) return WornAt::unknown;
  const auto loops = boundary_loops(G, F);
  const BoundaryLoop* top = nullptr;
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& l : loops) {
    if (l.vertices.size() < 3) continue;
    double y = 0;
    for (int v : l.vertices) y += G(v, 1);
    y /= static_cast<double>(l.vertices.size());
    if (y > best) best = y, top = &l;
  }
  if (!top) return WornAt::unknown;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, ymin = lo;
  for (int v : top->vertices) lo = std::min(lo, G(v, 0)), hi = std::max(hi, G(v, 0)), ymin = std::min(ymin, G(v, 1));
  const double opening = hi - lo;
  // The garment's width in the band from the opening's lowest point to 15% of its height below.
  const double gh = G.col(1).maxCoeff() - G.col(1).minCoeff();
  double wlo = std::numeric_limits<double>::infinity(), whi = -wlo;
  for (Eigen::Index i = 0; i < G.rows(); ++i) {
    if (G(i, 1) <= ymin && G(i, 1) >= ymin - 0.15 * gh) wlo = std::min(wlo, G(i, 0)), whi = std::max(whi, G(i, 0));
  }
  if (!(whi > wlo)) return WornAt::unknown;
  return opening < 0.7 * (whi - wlo) ? WornAt::shoulders : WornAt::waist;
}

}  // namespace

double distance_to_polyline(const Vector3d& p, const std::vector<Vector3d>& points, Vector3d* closest) {
  Vector3d best = points.front();
  double best_d = (p - best).norm();
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Vector3d a = points[i], ab = points[i + 1] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vector3d q = a + t * ab;
    const double d = (p - q).norm();
    if (d < best_d) best_d = d, best = q;
  }
  if (closest) *closest = best;
  return best_d;
}

std::vector<SleeveOpening> find_sleeves(const Eigen::Ref<const MatX3d>& V_in, const Eigen::Ref<const MatX3i>& F_in,
                                        double min_radius) {
  const MatX3d V = V_in;
  const MatX3i F = F_in;
  std::vector<SleeveOpening> out;
  if (F.rows() == 0 || V.rows() == 0) return out;
  const auto loops = boundary_loops(V, F);
  struct Loop {
    Vector3d c;
    const BoundaryLoop* l;
  };
  std::vector<Loop> ls;
  for (const auto& l : loops) {
    if (l.vertices.size() < 3) continue;
    Vector3d c = Vector3d::Zero();
    for (int v : l.vertices) c += V.row(v).transpose();
    ls.push_back({c / static_cast<double>(l.vertices.size()), &l});
  }
  // The neck (highest) and the hem (lowest) are never sleeves.
  if (ls.size() < 3) return out;
  std::sort(ls.begin(), ls.end(), [](const Loop& a, const Loop& b) { return a.c.y() < b.c.y(); });
  const double xlo = V.col(0).minCoeff(), xhi = V.col(0).maxCoeff();
  const double ylo = V.col(1).minCoeff(), yhi = V.col(1).maxCoeff();
  const double xm = 0.5 * (xlo + xhi), width = xhi - xlo, ymid = 0.5 * (ylo + yhi);
  // Openings no wider than a wrist (a collapsed slit) cannot take an arm.
  auto radius = [&](const Loop& l) { return std::sqrt(polygon_vector_area(V, l.l->vertices).norm() / std::numbers::pi); };
  const double neck_half = 0.5 * (ls.back().l ? [&] {
    double lo = 1e300, hi = -1e300;
    for (int v : ls.back().l->vertices) lo = std::min(lo, V(v, 0)), hi = std::max(hi, V(v, 0));
    return hi - lo;
  }() : 0.0);
  const Loop* best[2] = {nullptr, nullptr};  // right, left
  for (size_t i = 1; i + 1 < ls.size(); ++i) {
    const Loop& l = ls[i];
    const double lateral = std::abs(l.c.x() - xm);
    if (l.c.y() < ymid || lateral <= std::max(neck_half, 0.1 * width) || radius(l) < min_radius) continue;
    const int side = l.c.x() > xm ? 1 : 0;
    if (!best[side] || std::abs(l.c.x() - xm) > std::abs(best[side]->c.x() - xm)) best[side] = &l;
  }
  for (int side : {1, 0}) {
    if (!best[side]) continue;
    SleeveOpening s;
    s.left = side == 1;
    s.centre = best[side]->c;
    const Vector3d va = polygon_vector_area(V, best[side]->l->vertices);
    s.radius = std::sqrt(va.norm() / std::numbers::pi);
    // A sleeve reaches past the torso; an armhole (sleeveless) sits at its side.
    s.sleeve = std::abs(s.centre.x() - xm) > 0.25 * width;
    if (va.norm() > 0) s.inward = va.normalized();
    if (s.inward.x() * (xm - s.centre.x()) < 0) s.inward = -s.inward;  // toward the garment's middle
    s.rim = best[side]->l->vertices;
    out.push_back(std::move(s));
  }
  return out;
}

FitMeasure measure_fit(const Eigen::Ref<const MatX3d>& body_V, const Eigen::Ref<const MatX3i>& body_F,
                       const Eigen::Ref<const MatX3d>& garment_V) {
  const MatX3d W = body_V, G = garment_V;
  const MatX3i F = body_F;
  return measure(signed_distances(W, correspond(W, F, G), G));
}

FitResult fit_body(const PosableBody& body, const Eigen::Ref<const MatX3d>& garment_V,
                   const Eigen::Ref<const MatX3i>& garment_F_in, const FitOptions& o) {
  if (garment_V.rows() < 4 || !garment_V.allFinite()) {
    throw InvalidInputError("fit: the garment needs at least 4 finite vertices");
  }
  const MatX3d G = garment_V;
  const MatX3i garment_F = garment_F_in;
  Problem pb(body, G, o);
  FitResult res;
  using clk = std::chrono::steady_clock;

  // Initial placement: the garment's top at the body's shoulders (tops, dresses) or at its waist
  // (skirts, trousers), as its openings say (worn_at), centred on the torso there; when they do
  // not say, a few rigid steps from each and the best kept.
  const MatX3d& B0 = pb.rest(pb.x0());
  const double by0 = B0.col(1).minCoeff(), bh = B0.col(1).maxCoeff() - by0;
  pb.set_scale_bounds(bh);
  const double bcx = 0.5 * (B0.col(0).minCoeff() + B0.col(0).maxCoeff());
  const double gtop = G.col(1).maxCoeff();
  const double gcx = 0.5 * (G.col(0).minCoeff() + G.col(0).maxCoeff());
  const double gcz = 0.5 * (G.col(2).minCoeff() + G.col(2).maxCoeff());
  std::vector<int> rigid = {0, 1, 2, 3, 4, 5, 6};
  VectorXd best_x;
  double best_e = 1e300;
  Vector3d best_anchor = Vector3d::Zero();  // rest-frame point the garment's top was placed at
  const auto t_init = clk::now();
  std::vector<double> levels;
  const WornAt worn = worn_at(G, garment_F);
  if (worn != WornAt::waist) levels.push_back(0.84);
  if (worn != WornAt::shoulders) levels.push_back(0.62);
  for (double level : levels) {
    const double ly = by0 + level * bh;
    double zs = 0;
    int zn = 0;
    for (Eigen::Index i = 0; i < B0.rows(); ++i) {
      if (std::abs(B0(i, 1) - ly) < 0.03 * bh && std::abs(B0(i, 0) - bcx) < 0.1 * bh) {
        zs += B0(i, 2);
        ++zn;
      }
    }
    VectorXd x = pb.x0();
    x[4] = gcx - bcx;
    x[5] = gtop - ly;
    x[6] = gcz - (zn > 0 ? zs / zn : 0.0);
    double E = pb.energy(x, false), mu = 1e-3;
    for (int it = 0; it < 4; ++it) {
      if (!pb.step(x, E, mu, rigid, false)) break;
    }
    if (E < best_e) {
      best_e = E;
      best_x = x;
      best_anchor = Vector3d(bcx, ly, zn > 0 ? zs / zn : 0.0);
    }
  }
  VectorXd x = best_x;
  auto measure_at = [&](const VectorXd& xx) {
    const MatX3d W = pb.world(xx);
    return measure(signed_distances(W, correspond(W, body.faces(), G), G));
  };
  {
    FitStage st;
    st.name = "initial";
    st.before = st.after = measure_at(x);
    st.energy_before = st.energy_after = best_e;
    st.seconds = std::chrono::duration<double>(clk::now() - t_init).count();
    res.stages.push_back(st);
  }
  auto run_stage = [&](const std::string& name, const std::vector<int>& active, int iterations, bool pen) {
    const auto t0 = clk::now();
    FitStage st;
    st.name = name;
    st.before = measure_at(x);
    double E = pb.energy(x, pen), mu = 1e-3;
    st.energy_before = E;
    for (int it = 0; it < iterations; ++it) {
      const double prev = E;
      const bool moved = pb.step(x, E, mu, active, pen);
      st.iterations = it + 1;
      if (o.progress) o.progress(name, it + 1, iterations, E);
      if (!moved || prev - E < 1e-7 * prev) break;
    }
    st.energy_after = E;
    st.after = measure_at(x);
    st.seconds = std::chrono::duration<double>(clk::now() - t0).count();
    res.stages.push_back(st);
  };
  run_stage("rigid", rigid, o.rigid_iterations, false);
  // The arms into the sleeves: the sleeve term over the arm joints alone first (the Chamfer term
  // alone lets an arm leave through a side seam, or rise into a wide sleeve's top), then with
  // everything else in the stages after.
  if (worn == WornAt::shoulders && o.sleeve_weight > 0 && o.fit_pose) {
    std::vector<Problem::Arm> arms;
    const auto& sk = body.skeleton();
    for (const SleeveOpening& so : find_sleeves(G, garment_F)) {
      const std::string side = so.left ? "left" : "right";
      const int sh = sk.find(side + "_shoulder"), el = sk.find(side + "_elbow"), wr = sk.find(side + "_wrist");
      if (sh < 0 || el < 0 || wr < 0) continue;
      // A sleeve also gives the arm its direction (a point one opening radius inside it); an
      // armhole only the point the arm passes through.
      arms.push_back({{so.centre, so.sleeve ? Vector3d(so.centre + so.radius * so.inward) : so.centre}, sh, el, wr});
      FitResult::SleeveFit sf;
      sf.side = side;
      sf.centre = so.centre;
      res.sleeves.push_back(sf);
    }
    if (!arms.empty() && body.joints(pb.x0().segment(7, pb.S_), pb.pose(pb.x0())).rows() > 0) {
      pb.set_sleeves(std::move(arms));
      pb.use_sleeves(true);
      const VectorXd r0 = pb.sleeve_residuals(x);
      for (size_t k = 0; k < res.sleeves.size(); ++k) {
        res.sleeves[k].distance_before = r0.segment<3>(6 * static_cast<Eigen::Index>(k)).norm();
      }
      std::vector<int> arm_unknowns;
      for (size_t k = 0; k < pb.joints_.size(); ++k) {
        const std::string& n = body.skeleton().names[static_cast<size_t>(pb.joints_[k])];
        if (n.find("shoulder") != std::string::npos || n.find("elbow") != std::string::npos) {
          for (int c = 0; c < 3; ++c) arm_unknowns.push_back(pb.pose_begin() + 3 * static_cast<int>(k) + c);
        }
      }
      if (!arm_unknowns.empty()) run_stage("sleeves", arm_unknowns, o.pose_shape_iterations, false);
    } else {
      res.sleeves.clear();
    }
  }
  std::vector<int> all = rigid;
  if (o.fit_shape) {
    for (int k = 0; k < pb.S_; ++k) all.push_back(7 + k);
  }
  if (o.fit_pose) {
    for (int k = pb.pose_begin(); k < pb.size(); ++k) all.push_back(k);
  }
  if (all.size() > rigid.size()) run_stage("pose_shape", all, o.pose_shape_iterations, false);
  // The interpenetration term adapts the body's scale, shape and pose only: with rotation and
  // translation free it moved the body of a flat garment up out of it (the garment then covered
  // hips and legs, not the torso: 0.08 m higher, mean distance 33 -> 48 mm), which no drape can
  // undo. What the body cannot resolve, the drape's dressing phase does (gg/sim/drape.h).
  std::vector<int> non_rigid = {0};
  non_rigid.insert(non_rigid.end(), all.begin() + static_cast<std::ptrdiff_t>(rigid.size()), all.end());
  if (!o.penetration_moves_rigid) {
    // Scaled about where the garment was placed (its top at the shoulders or the waist): scaled
    // about the soles, a smaller body also dropped its shoulders out of the top it wears.
    pb.anchor(x, best_anchor);
    run_stage("penetration", non_rigid, o.penetration_iterations, true);
    pb.unanchor(x);
  } else {
    run_stage("penetration", all, o.penetration_iterations, true);
  }

  if (!res.sleeves.empty()) {
    const VectorXd r1 = pb.sleeve_residuals(x);
    for (size_t k = 0; k < res.sleeves.size(); ++k) {
      res.sleeves[k].distance_after = r1.segment<3>(6 * static_cast<Eigen::Index>(k)).norm();
    }
  }
  res.placement = worn == WornAt::shoulders ? "shoulders" : worn == WornAt::waist ? "waist" : "best of shoulders and waist";
  res.V = pb.world(x);
  res.F = body.faces();
  res.scale = std::exp(x[0]);
  res.R = rodrigues(x.segment<3>(1));
  res.t = x.segment<3>(4);
  res.shape = x.segment(7, pb.S_);
  res.pose = pb.pose(x);
  return res;
}

}  // namespace gg::body
