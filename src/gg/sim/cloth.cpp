#include <Eigen/Geometry>

#include "gg/sim/cloth.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/sim/body_sdf.h"
#include "gg/sim/cloth_energy.h"
#include "gg/sim/cloth_model.h"

namespace gg::sim {
namespace {

using Vec3 = Eigen::Vector3d;

// Greedy colouring of constraints (each a list of vertices) so that no two constraints of one
// colour share a vertex: the constraints of a colour are projected in parallel without races, and
// the result does not depend on the thread count. Returns the constraint order and colour ranges.
struct Coloring {
  std::vector<int> order;        // constraints sorted by colour (stable)
  std::vector<int> color_start;  // #colours + 1
};

template <int K>
Coloring color_constraints(const Eigen::Matrix<int, Eigen::Dynamic, K>& C, int num_vertices) {
  const int n = static_cast<int>(C.rows());
  std::vector<std::uint64_t> used(num_vertices, 0);
  std::vector<int> color(n);
  int num_colors = 0;
  for (int c = 0; c < n; ++c) {
    std::uint64_t mask = 0;
    for (int k = 0; k < K; ++k) mask |= used[C(c, k)];
    int col = 64;  // constraints that find no free colour share the last, serial one
    if (~mask != 0) col = std::countr_zero(~mask);
    color[c] = col;
    if (col < 64) {
      for (int k = 0; k < K; ++k) used[C(c, k)] |= std::uint64_t{1} << col;
    }
    num_colors = std::max(num_colors, col + 1);
  }
  Coloring out;
  out.color_start.assign(num_colors + 1, 0);
  for (int c = 0; c < n; ++c) ++out.color_start[color[c] + 1];
  for (int k = 0; k < num_colors; ++k) out.color_start[k + 1] += out.color_start[k];
  out.order.resize(n);
  std::vector<int> fill(out.color_start.begin(), out.color_start.end() - 1);
  for (int c = 0; c < n; ++c) out.order[fill[color[c]]++] = c;
  return out;
}

// Calls body(constraint) for every constraint, colour by colour; in parallel within a colour
// except for the overflow colour 64.
template <class Body>
void for_each_colored(const Coloring& col, Body&& body) {
  const int num_colors = static_cast<int>(col.color_start.size()) - 1;
  for (int k = 0; k < num_colors; ++k) {
    const int b = col.color_start[k], e = col.color_start[k + 1];
    if (k == 64) {
      for (int i = b; i < e; ++i) body(col.order[i]);
      continue;
    }
    parallel_for(
        static_cast<std::size_t>(e - b),
        [&](std::size_t i0, std::size_t i1) {
          for (std::size_t i = i0; i < i1; ++i) body(col.order[b + i]);
        },
        512);
  }
}

}  // namespace

struct ClothSolver::Impl {
  ClothParams params;
  ClothModel model;
  MatX3d rest;     // rest positions
  MatX3d x, v, p;  // positions, velocities, substep start positions
  Eigen::VectorXd inv_mass, base_inv_mass;
  Eigen::VectorXd stretch_alpha, bend_alpha;  // XPBD compliances per edge / hinge
  Coloring edge_colors, hinge_colors;
  BodySdf body;
  std::vector<char> pinned;
  int grabbed = -1;
  Vec3 grab_target = Vec3::Zero();
  double self_thickness = 0;
  // Self-collision: candidate pairs (i < j) with their minimum distance, rebuilt as needed.
  std::vector<std::pair<int, int>> self_pairs;
  std::vector<double> self_min;
  int substeps_since_rebuild = 1 << 30;
  int rebuild_interval = 1;
  // Spatial hash scratch.
  std::vector<int> cell_start, cell_entries;
  Eigen::VectorXd lambda_stretch;  // XPBD multipliers of the stretch constraints, this substep
  // Erosion of the collider (m): collisions see distance + inset. inset_from -> inset_to over the
  // substeps of a step; `inset` is the value of the current substep.
  double inset = 0, inset_from = 0, inset_to = 0;

  // Signed distance to the collider the cloth sees (the body eroded by the current inset).
  double collider_distance(const Vec3& q, Vec3* grad = nullptr) const {
    return body.distance(q, grad) + inset;
  }

  void substep(double dt, int s, int substeps, const Vec3& grab_from);
  void solve_stretch(double dt);
  void solve_bending(double dt);
  void solve_stretch_limit();
  double project_edge(int i, int j, const Vec3& d, double c, double alpha, double acc);
  void solve_self_collision();
  void solve_body_collision();
  void project_body();
  double max_resolve_step() const;
  void rebuild_self_pairs(double radius);
};

ClothSolver::ClothSolver(const MatX3d& V, const MatX3i& F, const ClothParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (V.rows() == 0 || F.rows() == 0) throw InvalidInputError("cloth mesh is empty");
  if (!V.allFinite()) throw InvalidInputError("cloth mesh has non-finite coordinates");
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) {
    throw InvalidInputError("cloth mesh faces reference missing vertices");
  }
  if (!(params.density > 0) || !(params.stretch_compliance >= 0) ||
      !(params.bend_compliance >= 0) || params.substeps < 1 || params.stretch_iterations < 1 ||
      params.limit_iterations < 0 || !(params.thickness >= 0) ||
      !(params.friction >= 0) || !(params.air_damping >= 0) || !(params.sdf_cell > 0) || !params.gravity.allFinite()) {
    throw InvalidInputError(
        "cloth parameters: density must be > 0; compliances, thickness, friction and damping >= 0; "
        "substeps and stretch iterations >= 1, limit iterations >= 0");
  }
  m.params = params;
  m.rest = V;
  m.x = V;
  m.v.setZero(V.rows(), 3);
  m.p = V;
  m.model = build_cloth_model(V, F, params.density, params.flat_rest);
  m.base_inv_mass = m.model.mass.cwiseInverse();
  m.inv_mass = m.base_inv_mass;
  m.pinned.assign(V.rows(), 0);
  const int ne = static_cast<int>(m.model.E.rows()), nh = static_cast<int>(m.model.H.rows());
  m.stretch_alpha.resize(ne);
  m.lambda_stretch.setZero(ne);
  for (int e = 0; e < ne; ++e) {
    const double a = m.model.edge_area(e), l0 = m.model.rest_length(e);
    m.stretch_alpha(e) = a > 0 ? params.stretch_compliance * l0 * l0 / a : 0.0;
  }
  m.bend_alpha.resize(nh);
  for (int h = 0; h < nh; ++h) m.bend_alpha(h) = params.bend_compliance / m.model.hinge_weight(h);
  m.edge_colors = color_constraints<2>(m.model.E, static_cast<int>(V.rows()));
  m.hinge_colors = color_constraints<4>(m.model.H, static_cast<int>(V.rows()));
  m.self_thickness =
      params.self_thickness > 0 ? params.self_thickness : 0.5 * m.model.median_edge_length;
}

ClothSolver::~ClothSolver() = default;
ClothSolver::ClothSolver(ClothSolver&&) noexcept = default;
ClothSolver& ClothSolver::operator=(ClothSolver&&) noexcept = default;

void ClothSolver::set_body(const MatX3d& V, const MatX3i& F) {
  BodySdfOptions o;
  o.cell = impl_->params.sdf_cell;
  impl_->body = BodySdf(V, F, o);
}

void ClothSolver::set_body_sdf(BodySdf sdf) { impl_->body = std::move(sdf); }

namespace {
void check_inset(double inset) {
  if (!(inset >= 0) || !std::isfinite(inset)) {
    throw InvalidInputError("body inset must be a finite distance >= 0 (m)");
  }
}
}  // namespace

void ClothSolver::set_body_inset(double inset) {
  check_inset(inset);
  impl_->inset = impl_->inset_from = impl_->inset_to = inset;
}

void ClothSolver::set_body_inset_target(double inset) {
  check_inset(inset);
  impl_->inset_to = inset;
}

double ClothSolver::body_inset() const { return impl_->inset; }

void ClothSolver::set_gravity(const Eigen::Vector3d& gravity) {
  if (!gravity.allFinite()) throw InvalidInputError("gravity must be finite");
  impl_->params.gravity = gravity;
}

void ClothSolver::set_pinned(const std::vector<int>& vertices) {
  Impl& m = *impl_;
  std::fill(m.pinned.begin(), m.pinned.end(), 0);
  for (int i : vertices) {
    if (i < 0 || i >= m.x.rows()) {
      throw InvalidInputError("pinned vertex " + std::to_string(i) + " is not in the mesh (" +
                              std::to_string(m.x.rows()) + " vertices)");
    }
    m.pinned[i] = 1;
  }
  for (int i = 0; i < m.x.rows(); ++i) {
    m.inv_mass(i) = (m.pinned[i] || i == m.grabbed) ? 0.0 : m.base_inv_mass(i);
    if (m.pinned[i]) m.v.row(i).setZero();
  }
}

void ClothSolver::set_rest_lengths(const Eigen::VectorXd& rest_length) {
  Impl& m = *impl_;
  const Eigen::Index ne = m.model.E.rows();
  if (rest_length.size() != ne) {
    throw InvalidInputError("rest lengths: " + std::to_string(rest_length.size()) + " given for " +
                            std::to_string(ne) + " edges");
  }
  if (!rest_length.allFinite() || !(rest_length.size() == 0 || rest_length.minCoeff() > 0)) {
    throw InvalidInputError("rest lengths must be positive and finite");
  }
  m.model.rest_length = rest_length;
  for (Eigen::Index e = 0; e < ne; ++e) {
    const double a = m.model.edge_area(e), l0 = rest_length(e);
    m.stretch_alpha(e) = a > 0 ? m.params.stretch_compliance * l0 * l0 / a : 0.0;
  }
}

const Eigen::MatrixX2i& ClothSolver::edges() const { return impl_->model.E; }

void ClothSolver::grab(int vertex, const Eigen::Vector3d& target) {
  Impl& m = *impl_;
  if (vertex < 0 || vertex >= m.x.rows()) {
    throw InvalidInputError("grabbed vertex " + std::to_string(vertex) + " is not in the mesh");
  }
  if (m.grabbed >= 0 && m.grabbed != vertex && !m.pinned[m.grabbed]) {
    m.inv_mass(m.grabbed) = m.base_inv_mass(m.grabbed);
  }
  m.grabbed = vertex;
  m.grab_target = target;
  m.inv_mass(vertex) = 0;
}

void ClothSolver::release() {
  Impl& m = *impl_;
  if (m.grabbed >= 0 && !m.pinned[m.grabbed]) m.inv_mass(m.grabbed) = m.base_inv_mass(m.grabbed);
  m.grabbed = -1;
}

const MatX3d& ClothSolver::positions() const { return impl_->x; }
const MatX3d& ClothSolver::velocities() const { return impl_->v; }
const ClothParams& ClothSolver::params() const { return impl_->params; }
int ClothSolver::num_vertices() const { return static_cast<int>(impl_->x.rows()); }

double ClothSolver::body_distance(const Eigen::Vector3d& q) const {
  return impl_->body.distance(q);
}

FrameStats ClothSolver::measure() const {
  const Impl& m = *impl_;
  FrameStats s;
  const int ne = static_cast<int>(m.model.E.rows());
  double sum = 0;
  for (int e = 0; e < ne; ++e) {
    const double l0 = m.model.rest_length(e);
    if (l0 <= 0) continue;
    const double l = (m.x.row(m.model.E(e, 1)) - m.x.row(m.model.E(e, 0))).norm();
    const double strain = std::abs(l - l0) / l0;
    sum += strain;
    s.max_strain = std::max(s.max_strain, strain);
  }
  s.mean_strain = ne > 0 ? sum / ne : 0;
  for (int i = 0; i < m.x.rows(); ++i) {
    s.kinetic_energy += 0.5 * m.model.mass(i) * m.v.row(i).squaredNorm();
    if (!m.body.empty() && m.body.distance(m.x.row(i).transpose()) < 0) ++s.penetrating;
  }
  return s;
}

FrameStats ClothSolver::step(double frame_dt) {
  Impl& m = *impl_;
  if (!(frame_dt > 0)) throw InvalidInputError("frame time step must be > 0");
  const auto t0 = std::chrono::steady_clock::now();
  const MatX3d start = m.x;
  const int n = m.params.substeps;
  const double dt = frame_dt / n;
  const Vec3 grab_from = m.grabbed >= 0 ? Vec3(m.x.row(m.grabbed)) : Vec3::Zero();
  m.inset_from = m.inset;
  for (int s = 0; s < n; ++s) {
    m.inset = m.inset_from + (m.inset_to - m.inset_from) * double(s + 1) / n;
    m.substep(dt, s, n, grab_from);
  }
  m.inset = m.inset_to;
  FrameStats stats = measure();
  const double moved2 = 0.0003 * 0.0003;
  for (int i = 0; i < m.x.rows(); ++i) {
    if ((m.x.row(i) - start.row(i)).squaredNorm() > moved2) ++stats.moving_vertices;
  }
  stats.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

void ClothSolver::Impl::substep(double dt, int s, int substeps, const Vec3& grab_from) {
  const int nv = static_cast<int>(x.rows());
  const double damping = std::exp(-params.air_damping * dt);
  const Vec3 g = params.gravity;
  p = x;
  parallel_for(nv, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (inv_mass(i) == 0) continue;
      Vec3 vi = v.row(i).transpose();
      vi = (vi + dt * g) * damping;
      v.row(i) = vi.transpose();
      x.row(i) += dt * vi.transpose();
    }
  });
  if (grabbed >= 0) {
    x.row(grabbed) = (grab_from + (grab_target - grab_from) * double(s + 1) / substeps).transpose();
  }
  // Stretch: several XPBD passes with accumulated multipliers (one pass leaves the edges a
  // garment hangs from far from converged: their error grows with the length of the hanging
  // chain times g dt^2).
  lambda_stretch.setZero();
  for (int k = 0; k < params.stretch_iterations; ++k) solve_stretch(dt);
  solve_bending(dt);
  if (params.stretch_limit >= 0) solve_stretch_limit();
  if (params.self_collision) solve_self_collision();
  if (!body.empty()) {
    solve_body_collision();
    // The body push undoes part of what the strain limit did where the garment hangs on the body
    // (shoulders): alternate limit passes and plain body projections so both end satisfied.
    if (params.stretch_limit >= 0) {
      for (int k = 0; k < params.limit_iterations; ++k) {
        solve_stretch_limit();
        project_body();
      }
    }
  }
  const double inv_dt = 1.0 / dt;
  parallel_for(nv, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) v.row(i) = (x.row(i) - p.row(i)) * inv_dt;
  });
  for (int i = 0; i < nv; ++i) {
    if (pinned[i]) v.row(i).setZero();
  }
}

void ClothSolver::Impl::solve_stretch(double dt) {
  const double inv_dt2 = 1.0 / (dt * dt);
  for_each_colored(edge_colors, [&](int e) {
    const int i = model.E(e, 0), j = model.E(e, 1);
    const double wi = inv_mass(i), wj = inv_mass(j);
    if (wi + wj <= 0) return;
    const double alpha = stretch_alpha(e) * inv_dt2;
    Vec3 d = x.row(j) - x.row(i);
    const double l = d.norm();
    if (l <= 0) return;
    d /= l;
    const double c = l - model.rest_length(e);
    lambda_stretch(e) += project_edge(i, j, d, c, alpha, lambda_stretch(e));
  });
}

// One distance-constraint projection of edge (i, j): d the unit vector from i to j, c = l - target,
// alpha the constraint's compliance / dt^2, acc the multiplier accumulated so far this substep
// (XPBD). Returns the multiplier increment (positive: the edge was shortened).
double ClothSolver::Impl::project_edge(int i, int j, const Vec3& d, double c, double alpha,
                                       double acc) {
  const double wi = inv_mass(i), wj = inv_mass(j);
  const double denom = wi + wj + alpha;
  if (!(denom > 0)) return 0.0;
  const double lambda = (c - alpha * acc) / denom;
  x.row(i) += (wi * lambda) * d.transpose();
  x.row(j) -= (wj * lambda) * d.transpose();
  return lambda;
}

void ClothSolver::Impl::solve_stretch_limit() {
  const double limit = 1.0 + params.stretch_limit;
  for_each_colored(edge_colors, [&](int e) {
    const int i = model.E(e, 0), j = model.E(e, 1);
    const double wi = inv_mass(i), wj = inv_mass(j);
    if (wi + wj <= 0) return;
    Vec3 d = x.row(j) - x.row(i);
    const double l = d.norm(), lmax = limit * model.rest_length(e);
    if (l <= lmax) return;
    d /= l;
    project_edge(i, j, d, l - lmax, 0.0, 0.0);
  });
}

void ClothSolver::Impl::solve_bending(double dt) {
  const double inv_dt2 = 1.0 / (dt * dt);
  for_each_colored(hinge_colors, [&](int h) {
    int id[4];
    double w[4];
    double wsum_mass = 0;
    for (int k = 0; k < 4; ++k) id[k] = model.H(h, k), w[k] = inv_mass(id[k]), wsum_mass += w[k];
    if (wsum_mass <= 0) return;
    Eigen::Matrix<double, 3, 4> gr;
    const double theta = dihedral_angle(x.row(id[0]), x.row(id[1]), x.row(id[2]), x.row(id[3]), &gr);
    const double c = wrap_angle(theta - model.rest_angle(h));
    double denom = bend_alpha(h) * inv_dt2;
    for (int k = 0; k < 4; ++k) denom += w[k] * gr.col(k).squaredNorm();
    if (!(denom > 0)) return;
    const double dl = -c / denom;
    for (int k = 0; k < 4; ++k) x.row(id[k]) += (w[k] * dl) * gr.col(k).transpose();
  });
}

void ClothSolver::Impl::rebuild_self_pairs(double radius) {
  const int nv = static_cast<int>(x.rows());
  const double cell = radius;
  // A power-of-two table (a mask, not a division, per lookup); which cells share a bucket does
  // not change the pairs, only which candidates the distance test rejects.
  const int table = static_cast<int>(std::bit_ceil(static_cast<unsigned>(2 * nv + 1)));
  auto hash = [&](long long cx, long long cy, long long cz) {
    const unsigned long long h = static_cast<unsigned long long>((cx * 92837111LL) ^ (cy * 689287499LL) ^ (cz * 283923481LL));
    return static_cast<int>((h ^ (h >> 29)) & static_cast<unsigned long long>(table - 1));
  };
  // Each vertex's cell, computed once.
  std::vector<std::array<long long, 3>> cells(nv);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) cells[i][k] = static_cast<long long>(std::floor(x(i, k) / cell));
  cell_start.assign(table + 1, 0);
  cell_entries.resize(nv);
  std::vector<int> bucket(nv);
  for (int i = 0; i < nv; ++i) ++cell_start[bucket[i] = hash(cells[i][0], cells[i][1], cells[i][2])];
  for (int k = 0; k < table; ++k) cell_start[k + 1] += cell_start[k];
  for (int i = nv - 1; i >= 0; --i) cell_entries[--cell_start[bucket[i]]] = i;
  self_pairs.clear();
  self_min.clear();
  const double r2 = radius * radius;
  // Candidates of one vertex i, sorted by j and deduplicated (hash collisions can list a cell
  // twice): the pairs come out sorted by (i, j), a fixed order.
  std::vector<std::pair<int, double>> near;
  for (int i = 0; i < nv; ++i) {
    const long long cx = cells[i][0], cy = cells[i][1], cz = cells[i][2];
    near.clear();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int hc = hash(cx + dx, cy + dy, cz + dz);
          for (int q = cell_start[hc]; q < cell_start[hc + 1]; ++q) {
            const int j = cell_entries[q];
            if (j <= i) continue;
            if ((x.row(i) - x.row(j)).squaredNorm() > r2) continue;
            const double rest_d = (rest.row(i) - rest.row(j)).norm();
            const double dmin = std::min(self_thickness, rest_d);
            if (dmin <= 0) continue;
            near.emplace_back(j, dmin);
          }
        }
    std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t k = 0; k < near.size(); ++k) {
      if (k > 0 && near[k].first == near[k - 1].first) continue;
      self_pairs.emplace_back(i, near[k].first);
      self_min.push_back(near[k].second);
    }
  }
}

void ClothSolver::Impl::solve_self_collision() {
  // Candidates within twice the thickness stay valid while no vertex moves more than half a
  // thickness relative to another; the interval follows from the fastest vertex.
  if (substeps_since_rebuild >= rebuild_interval) {
    rebuild_self_pairs(2 * self_thickness);
    substeps_since_rebuild = 0;
    double vmax2 = 0;
    for (int i = 0; i < x.rows(); ++i) vmax2 = std::max(vmax2, (x.row(i) - p.row(i)).squaredNorm());
    const double step = std::sqrt(vmax2);
    rebuild_interval =
        step > 0 ? std::clamp(static_cast<int>(0.5 * self_thickness / (2 * step)), 1, 32) : 32;
  }
  ++substeps_since_rebuild;
  for (std::size_t k = 0; k < self_pairs.size(); ++k) {
    const int i = self_pairs[k].first, j = self_pairs[k].second;
    const double wi = inv_mass(i), wj = inv_mass(j);
    if (wi + wj <= 0) continue;
    Vec3 d = x.row(j) - x.row(i);
    const double l = d.norm(), dmin = self_min[k];
    if (l >= dmin || l <= 0) continue;
    d /= l;
    const double corr = (dmin - l) / (wi + wj);
    x.row(i) -= (wi * corr) * d.transpose();
    x.row(j) += (wj * corr) * d.transpose();
    // Friction between the layers: cancel part of their relative tangential motion.
    const Vec3 rel = (x.row(j) - p.row(j)) - (x.row(i) - p.row(i));
    const Vec3 tang = rel - rel.dot(d) * d;
    const double tl = tang.norm();
    if (tl > 0) {
      const double f = std::min(1.0, params.friction * (dmin - l) / tl);
      x.row(i) += (wi / (wi + wj) * f) * tang.transpose();
      x.row(j) -= (wj / (wi + wj) * f) * tang.transpose();
    }
  }
}

// Vertices that start a substep inside the body (initial penetrations, e.g. where a fitted body
// still crosses the garment) are moved out by at most this much per substep, so that the strain
// limit can bring their neighbours along; the move is applied to the substep's start position
// too, so it adds no velocity.
double ClothSolver::Impl::max_resolve_step() const {
  return std::max(0.25 * model.median_edge_length, 1e-4);
}

// Pushes vertices closer to the body than the collision thickness out along the distance
// gradient (no friction, no continuous test: used between strain-limit passes); out of the body
// by at most max_resolve_step().
void ClothSolver::Impl::project_body() {
  const double th = params.thickness, cap = max_resolve_step();
  parallel_for(x.rows(), [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (inv_mass(i) == 0) continue;
      Vec3 q = x.row(i).transpose();
      Vec3 n;
      const double d = collider_distance(q, &n);
      if (d >= th) continue;
      const double nl = n.norm();
      if (!(nl > 0)) continue;
      n /= nl;
      double pen = th - d;
      if (d < 0 && pen > cap) pen = cap;
      const Vec3 push = pen * n;
      x.row(i) += push.transpose();
      if (d < 0) p.row(i) += push.transpose();
    }
  });
}

void ClothSolver::Impl::solve_body_collision() {
  const double th = params.thickness, mu = params.friction;
  const double min_step = 0.25 * body.cell_size();
  const double cap = max_resolve_step();
  parallel_for(x.rows(), [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (inv_mass(i) == 0) continue;
      const Vec3 start = p.row(i).transpose();
      Vec3 q = x.row(i).transpose();
      // Continuous part: march from the substep's start towards q by the distance bound; the
      // first point inside the body stops the motion there (no tunnelling through thin parts).
      const double ds = collider_distance(start);
      const double dq = collider_distance(q);
      const Vec3 seg = q - start;
      const double len = seg.norm();
      if (ds >= 0 && len > 0 && len >= ds + std::max(dq, 0.0)) {
        const Vec3 dir = seg / len;
        double t = 0, d = ds;
        while (true) {
          t += std::max(d, min_step);
          if (t >= len) break;
          d = collider_distance(start + t * dir);
          if (d < 0) {
            q = start + t * dir;
            break;
          }
        }
      }
      Vec3 n;
      const double d = collider_distance(q, &n);
      if (d < th) {
        const double nl = n.norm();
        if (nl > 0) {
          n /= nl;
          double pen = th - d;
          if (ds < 0) {
            // Started inside: resolve gradually and without adding velocity.
            pen = std::min(pen, cap);
            q += pen * n;
            x.row(i) = q.transpose();
            p.row(i) += (pen * n).transpose();
            continue;
          }
          q += pen * n;
          // Coulomb friction on this substep's tangential motion.
          const Vec3 disp = q - start;
          const Vec3 tang = disp - disp.dot(n) * n;
          const double tl = tang.norm();
          if (tl > 0) q -= tang * std::min(1.0, mu * pen / tl);
        }
      }
      x.row(i) = q.transpose();
    }
  });
}

}  // namespace gg::sim
