#include "gg/body/parametric_body.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include <fmt/core.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "gg/body/girth.h"
#include "gg/body/lbs.h"
#include "gg/body/mesh_implicit.h"
#include "gg/core/errors.h"

namespace gg::body {

using Eigen::Vector3d;

namespace {

constexpr double kPi = std::numbers::pi;

// Perimeter of the ellipse with half axes 1 and ratio (Ramanujan's approximation).
double unit_ellipse_perimeter(double ratio) {
  return kPi * (3 * (1 + ratio) - std::sqrt((3 + ratio) * (1 + 3 * ratio)));
}

// Monotone cubic (Fritsch-Carlson) interpolation through (x_i, y_i), x increasing; clamped outside.
double pchip(const std::vector<double>& x, const std::vector<double>& y, double t) {
  const int n = static_cast<int>(x.size());
  if (t <= x.front()) return y.front();
  if (t >= x.back()) return y.back();
  int i = 0;
  while (i + 2 < n && t > x[i + 1]) ++i;
  auto slope = [&](int k) { return (y[k + 1] - y[k]) / (x[k + 1] - x[k]); };
  auto tangent = [&](int k) {
    if (k == 0) return slope(0);
    if (k == n - 1) return slope(n - 2);
    const double d0 = slope(k - 1), d1 = slope(k);
    if (d0 * d1 <= 0) return 0.0;
    const double h0 = x[k] - x[k - 1], h1 = x[k + 1] - x[k];
    const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
    return (w1 + w2) / (w1 / d0 + w2 / d1);
  };
  const double h = x[i + 1] - x[i], s = (t - x[i]) / h;
  const double m0 = tangent(i) * h, m1 = tangent(i + 1) * h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * y[i] + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * y[i + 1] +
         (s3 - s2) * m1;
}

struct SegFrame {
  Vector3d u, e1, e2;
  double L;
};

SegFrame frame_of(const BodyImplicit::Segment& s) {
  SegFrame fr;
  const Vector3d d = s.b - s.a;
  fr.L = d.norm();
  fr.u = d / fr.L;
  fr.e1 = (s.e1 - s.e1.dot(fr.u) * fr.u).normalized();
  fr.e2 = fr.u.cross(fr.e1);
  return fr;
}

}  // namespace

BodyImplicit::BodyImplicit(const BodyShape& shape) : shape_(shape) {
  build();
  // Three fixed-point rounds make the tape-measured girths of the smooth union equal the
  // parameters (the union bulges slightly where other parts come close to the torso).
  const std::array<double, 3> target{shape.chest_girth, shape.waist_girth, shape.hip_girth};
  for (int round = 0; round < 3; ++round) {
    const auto levels = girth_levels();
    for (int k = 0; k < 3; ++k) {
      const double g = implicit_girth(*this, levels[k], torso_centre(levels[k]));
      if (g > 0) calibration_[k] *= target[k] / g;
    }
    build();
  }
}

BodyImplicit::BodyImplicit(const BodyShape& shape, const std::array<double, 3>& calibration)
    : shape_(shape), calibration_(calibration) {
  build();
}

void BodyImplicit::build() {
  const BodyShape& sh = shape_;
  const double H = sh.height, s = H / 1.70, sw = sh.shoulder_width, L = sh.leg_length,
               A = sh.arm_length;
  k_ = 0.008 * s;
  const double leg_angle = 4.0 * kPi / 180, arm_angle = 45.0 * kPi / 180;
  const double ankle_y = 0.045 * H;
  const double hip_y = ankle_y + L * std::cos(leg_angle);
  const double y_sh = 0.818 * H;
  const double y_waist = hip_y + 0.36 * (y_sh - hip_y);
  const double y_chest = hip_y + 0.68 * (y_sh - hip_y);

  const double a_hip = calibration_[2] * sh.hip_girth / unit_ellipse_perimeter(0.72);
  const double a_w = calibration_[1] * sh.waist_girth / unit_ellipse_perimeter(0.75);
  const double a_c = calibration_[0] * sh.chest_girth / unit_ellipse_perimeter(0.70);
  const double b_hip = 0.72 * a_hip, b_w = 0.75 * a_w, b_c = 0.70 * a_c;
  const double a_sh = 0.40 * sw, b_sh = 0.085 * s;
  ly_ = {hip_y - 0.075 * s, hip_y - 0.012 * s, y_waist, y_chest, 0.5 * (y_chest + y_sh), y_sh};
  la_ = {0.86 * a_hip, a_hip, a_w, a_c, 0.5 * (a_c + a_sh), a_sh};
  lb_ = {0.92 * b_hip, b_hip, b_w, b_c, 0.93 * b_c, b_sh};
  lz_ = {-0.008 * s, -0.010 * s, 0.0, 0.010 * s, 0.004 * s, -0.008 * s};
  cap_bot_ = 0.055 * s;
  cap_top_ = 0.05 * s;

  // Skeleton (rest = A-pose).
  Skeleton& sk = skeleton_;
  sk.names.clear();
  sk.parents.clear();
  std::vector<Vector3d> J;
  auto add = [&](const char* name, int parent, const Vector3d& p) {
    sk.names.emplace_back(name);
    sk.parents.push_back(parent);
    J.push_back(p);
    return static_cast<int>(J.size()) - 1;
  };
  const int pelvis = add("pelvis", -1, {0, hip_y, 0});
  const int spine = add("spine", pelvis, {0, y_waist, 0});
  const int chest = add("chest", spine, {0, y_chest, 0});
  const int neck = add("neck", chest, {0, y_sh, -0.008 * s});
  const int head = add("head", neck, {0, 0.89 * H, 0.005 * s});
  torso_joints_ = {pelvis, spine, chest};
  segments_.clear();
  ellipsoids_.clear();
  auto round_segment = [&](int joint, const Vector3d& a, const Vector3d& b, double ra, double rb) {
    const Vector3d u = (b - a).normalized();
    Vector3d ref = std::abs(u.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
    segments_.push_back({joint, a, b, ref, ra, ra, rb, rb, ra, rb});
  };
  segments_.push_back({neck, Vector3d(0, y_sh - 0.03 * s, -0.01 * s), J[head], Vector3d::UnitX(),
                       0.056 * s, 0.056 * s, 0.054 * s, 0.054 * s, 0.056 * s, 0.054 * s});
  ellipsoids_.push_back({head, Vector3d(0, 0.935 * H, 0.012 * s),
                         Vector3d(0.076 * s, 0.065 * H, 0.096 * s)});
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;  // left side on +x
    const std::string pre = side == 0 ? "left_" : "right_";
    const Vector3d shoulder(sx * sw / 2, y_sh - 0.012 * s, -0.005 * s);
    const Vector3d arm_dir(sx * std::cos(arm_angle), -std::sin(arm_angle), 0);
    const Vector3d elbow = shoulder + 0.54 * A * arm_dir;
    const Vector3d wrist = shoulder + A * arm_dir;
    const int clav = add((pre + "clavicle").c_str(), chest, {sx * 0.04 * s, y_sh, -0.01 * s});
    const int sho = add((pre + "shoulder").c_str(), clav, shoulder);
    const int elb = add((pre + "elbow").c_str(), sho, elbow);
    const int wri = add((pre + "wrist").c_str(), elb, wrist);
    round_segment(clav, J[clav], shoulder, 0.05 * s, 0.052 * s);
    round_segment(sho, shoulder, elbow, 0.047 * s, 0.038 * s);
    round_segment(elb, elbow, wrist, 0.037 * s, 0.027 * s);
    segments_.push_back({wri, wrist, wrist + 0.175 * s * arm_dir, Vector3d::UnitZ(), 0.038 * s,
                         0.017 * s, 0.040 * s, 0.011 * s, 0.02 * s, 0.025 * s});
  }
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const std::string pre = side == 0 ? "left_" : "right_";
    const Vector3d hip(sx * 0.47 * a_hip, hip_y, 0);
    const Vector3d leg_dir(sx * std::sin(leg_angle), -std::cos(leg_angle), 0);
    const Vector3d knee = hip + 0.52 * L * leg_dir;
    const Vector3d ankle = hip + L * leg_dir;
    const int hj = add((pre + "hip").c_str(), pelvis, hip);
    const int kj = add((pre + "knee").c_str(), hj, knee);
    const int aj = add((pre + "ankle").c_str(), kj, ankle);
    round_segment(hj, hip, knee, 0.43 * a_hip, 0.05 * s);
    round_segment(kj, knee, ankle, 0.048 * s, 0.033 * s);
    segments_.push_back({aj, Vector3d(ankle.x(), 0.032 * s, -0.045 * s),
                         Vector3d(ankle.x() + sx * 0.012 * s, 0.025 * s, 0.16 * s),
                         Vector3d::UnitX(), 0.032 * s, 0.032 * s, 0.042 * s, 0.024 * s, 0.035 * s,
                         0.03 * s});
  }
  sk.J.resize(static_cast<Eigen::Index>(J.size()), 3);
  for (size_t j = 0; j < J.size(); ++j) sk.J.row(static_cast<Eigen::Index>(j)) = J[j].transpose();
}

int BodyImplicit::num_parts() const {
  return 1 + static_cast<int>(segments_.size() + ellipsoids_.size());
}

BodyImplicit::LocalCoord BodyImplicit::part_coord(int part, const Vector3d& p) const {
  LocalCoord out;
  if (part == 0) {  // torso loft: (knot index + fraction, x / a, (z - zc) / b, cap offset / cap)
    const double yc = std::clamp(p.y(), ly_.front(), ly_.back());
    const double w = p.y() - yc;
    const double cap = w < 0 ? cap_bot_ : cap_top_;
    int i = 0;
    while (i + 2 < static_cast<int>(ly_.size()) && yc > ly_[i + 1]) ++i;
    const double phi = (yc - ly_[i]) / (ly_[i + 1] - ly_[i]);
    const double a = pchip(ly_, la_, yc), b = pchip(ly_, lb_, yc);
    out.c = {i + phi, p.x() / a, (p.z() - pchip(ly_, lz_, yc)) / b, w / cap};
    out.scale = std::min(a, b);
    return out;
  }
  const int si = part - 1;
  if (si < static_cast<int>(segments_.size())) {  // limb: (t along the axis, e1, e2, cap offset)
    const Segment& sg = segments_[si];
    const SegFrame fr = frame_of(sg);
    const Vector3d d = p - sg.a;
    const double t = std::clamp(d.dot(fr.u) / fr.L, 0.0, 1.0);
    const Vector3d q = d - t * fr.L * fr.u;
    const double r1 = sg.r1a + t * (sg.r1b - sg.r1a), r2 = sg.r2a + t * (sg.r2b - sg.r2a);
    const double w = q.dot(fr.u);
    out.c = {t, q.dot(fr.e1) / r1, q.dot(fr.e2) / r2, w / (w < 0 ? sg.cap_a : sg.cap_b)};
    out.scale = std::min(r1, r2);
    return out;
  }
  const Ellipsoid& el = ellipsoids_[si - segments_.size()];  // ellipsoid: (0, x, y, z) / radii
  const Vector3d q = (p - el.c).cwiseQuotient(el.r);
  out.c = {0.0, q.x(), q.y(), q.z()};
  out.scale = el.r.minCoeff();
  return out;
}

double BodyImplicit::part_value(int part, const Vector3d& p) const {
  const LocalCoord l = part_coord(part, p);
  return (std::sqrt(l.c[1] * l.c[1] + l.c[2] * l.c[2] + l.c[3] * l.c[3]) - 1) * l.scale;
}

double BodyImplicit::operator()(const Vector3d& p) const {
  const int n = num_parts();
  double vals[64];
  double m = 1e300;
  for (int i = 0; i < n; ++i) {
    vals[i] = part_value(i, p);
    m = std::min(m, vals[i]);
  }
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += std::exp(-(vals[i] - m) / k_);
  return m - k_ * std::log(sum);
}

std::array<double, 3> BodyImplicit::girth_levels() const { return {ly_[3], ly_[2], ly_[1]}; }

Eigen::Vector2d BodyImplicit::torso_centre(double y) const { return {0.0, pchip(ly_, lz_, y)}; }

PartCoord BodyImplicit::locate(const Vector3d& p) const {
  int best = 0;
  double bv = 1e300;
  for (int i = 0; i < num_parts(); ++i) {
    const double v = part_value(i, p);
    if (v < bv) {
      bv = v;
      best = i;
    }
  }
  return {best, part_coord(best, p).c};
}

Vector3d BodyImplicit::place(const PartCoord& c) const {
  if (c.part == 0) {
    const int n = static_cast<int>(ly_.size());
    const int i = std::clamp(static_cast<int>(std::floor(c.c[0])), 0, n - 2);
    const double phi = c.c[0] - i;
    const double yc = ly_[i] + phi * (ly_[i + 1] - ly_[i]);
    const double cap = c.c[3] < 0 ? cap_bot_ : cap_top_;
    return {c.c[1] * pchip(ly_, la_, yc), yc + c.c[3] * cap,
            pchip(ly_, lz_, yc) + c.c[2] * pchip(ly_, lb_, yc)};
  }
  const int si = c.part - 1;
  if (si < static_cast<int>(segments_.size())) {
    const Segment& sg = segments_[si];
    const SegFrame fr = frame_of(sg);
    const double t = c.c[0];
    const double r1 = sg.r1a + t * (sg.r1b - sg.r1a), r2 = sg.r2a + t * (sg.r2b - sg.r2a);
    const double cap = c.c[3] < 0 ? sg.cap_a : sg.cap_b;
    return sg.a + t * fr.L * fr.u + c.c[1] * r1 * fr.e1 + c.c[2] * r2 * fr.e2 + c.c[3] * cap * fr.u;
  }
  const Ellipsoid& el = ellipsoids_[si - segments_.size()];
  return el.c + Vector3d(c.c[1], c.c[2], c.c[3]).cwiseProduct(el.r);
}

Eigen::VectorXd BodyImplicit::joint_weights(const Vector3d& p) const {
  const int n = num_parts();
  std::vector<double> vals(n);
  double m = 1e300;
  for (int i = 0; i < n; ++i) {
    vals[i] = part_value(i, p);
    m = std::min(m, vals[i]);
  }
  const double kw = 1.5 * k_;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(skeleton_.num_joints());
  for (int i = 0; i < n; ++i) {
    const double e = std::exp(-(vals[i] - m) / kw);
    if (e < 1e-6) continue;
    if (i == 0) {
      // The torso follows pelvis, spine and chest by height (hat functions on their levels).
      const double yp = skeleton_.J(torso_joints_[0], 1), ys = skeleton_.J(torso_joints_[1], 1),
                   yc = skeleton_.J(torso_joints_[2], 1);
      const double y = p.y();
      if (y <= yp) {
        w[torso_joints_[0]] += e;
      } else if (y <= ys) {
        const double t = (y - yp) / (ys - yp);
        w[torso_joints_[0]] += e * (1 - t);
        w[torso_joints_[1]] += e * t;
      } else if (y <= yc) {
        const double t = (y - ys) / (yc - ys);
        w[torso_joints_[1]] += e * (1 - t);
        w[torso_joints_[2]] += e * t;
      } else {
        w[torso_joints_[2]] += e;
      }
    } else if (i - 1 < static_cast<int>(segments_.size())) {
      w[segments_[i - 1].joint] += e;
    } else {
      w[ellipsoids_[i - 1 - segments_.size()].joint] += e;
    }
  }
  return w / w.sum();
}

std::vector<Vector3d> BodyImplicit::seeds() const {
  std::vector<Vector3d> out;
  for (size_t k = 0; k < ly_.size(); ++k) {
    for (int q = 0; q < 8; ++q) {
      const double th = 2 * kPi * q / 8;
      out.emplace_back(la_[k] * std::cos(th), ly_[k], lz_[k] + lb_[k] * std::sin(th));
    }
  }
  for (const Segment& sg : segments_) {
    const SegFrame fr = frame_of(sg);
    for (double t : {0.2, 0.5, 0.8}) {
      const double r1 = sg.r1a + t * (sg.r1b - sg.r1a), r2 = sg.r2a + t * (sg.r2b - sg.r2a);
      for (int q = 0; q < 6; ++q) {
        const double th = 2 * kPi * q / 6;
        out.push_back(sg.a + t * fr.L * fr.u + r1 * std::cos(th) * fr.e1 + r2 * std::sin(th) * fr.e2);
      }
    }
    out.push_back(sg.b + sg.cap_b * fr.u);
  }
  for (const Ellipsoid& el : ellipsoids_) {
    for (int k = 0; k < 3; ++k) {
      Vector3d d = Vector3d::Zero();
      d[k] = el.r[k];
      out.push_back(el.c + d);
      out.push_back(el.c - d);
    }
  }
  return out;
}

Vector3d BodyImplicit::inside_point() const { return {0.0, 0.5 * (ly_[1] + ly_[2]), 0.0}; }

double BodyImplicit::bounding_radius() const { return 0.75 * shape_.height + 0.2; }

namespace {

// Uniform-Laplacian smoothing of per-vertex weights over the mesh edges, rows renormalised.
void smooth_weights(const MatX3i& F, Eigen::MatrixXd& W, int iterations) {
  const auto n = W.rows();
  std::vector<std::vector<int>> nb(static_cast<size_t>(n));
  for (int f = 0; f < F.rows(); ++f) {
    for (int e = 0; e < 3; ++e) {
      nb[F(f, e)].push_back(F(f, (e + 1) % 3));
      nb[F(f, (e + 1) % 3)].push_back(F(f, e));
    }
  }
  for (int it = 0; it < iterations; ++it) {
    Eigen::MatrixXd S = W;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (nb[i].empty()) continue;
      Eigen::RowVectorXd avg = Eigen::RowVectorXd::Zero(W.cols());
      for (int j : nb[i]) avg += W.row(j);
      S.row(i) = 0.5 * W.row(i) + 0.5 * avg / static_cast<double>(nb[i].size());
    }
    W.swap(S);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < W.cols(); ++j) {
      if (W(i, j) < 1e-4) W(i, j) = 0;
    }
    W.row(i) /= W.row(i).sum();
  }
}

}  // namespace

ParametricBody make_parametric_body(const BodyShape& shape, const BodyMeshOptions& options) {
  BodyShape checked;  // validates every parameter against its range
  for (const auto& p : shape_parameters()) set_shape_parameter(checked, p.name, shape.*p.member);
  const BodyImplicit body(shape);
  const double s = shape.height / 1.70;
  ImplicitMeshOptions mo;
  mo.angle_bound_deg = 30.0;
  mo.radius_bound = 0.0135 * s * options.edge_scale;
  mo.distance_bound = 0.0015 * s * options.edge_scale;
  mo.centre = body.inside_point();
  mo.bounding_radius = body.bounding_radius();
  mo.seeds = body.seeds();
  ParametricBody out;
  out.shape = shape;
  out.calibration = body.calibration();
  out.skeleton = body.skeleton();
  out.mesh = mesh_implicit_surface(body, mo);
  const auto n = out.mesh.V.rows();
  out.W.resize(n, out.skeleton.num_joints());
  out.coords.resize(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d p = out.mesh.V.row(i).transpose();
    out.W.row(i) = body.joint_weights(p).transpose();
    out.coords[static_cast<size_t>(i)] = body.locate(p);
  }
  smooth_weights(out.mesh.F, out.W, options.weight_smoothing_iterations);
  return out;
}

void reshape(const ParametricBody& body, const BodyShape& shape, MatX3d& V, MatX3d& J) {
  const BodyImplicit target(shape, body.calibration);
  const BodyImplicit source(body.shape, body.calibration);
  V.resize(body.mesh.V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    // Carry the offset between the mesh vertex and its part placement too, so reshape to the
    // template's own shape returns the template exactly.
    const PartCoord& c = body.coords[static_cast<size_t>(i)];
    const Vector3d off = body.mesh.V.row(i).transpose() - source.place(c);
    V.row(i) = (target.place(c) + off).transpose();
  }
  J = target.skeleton().J;
}

std::vector<Vector3d> body_pose(const Skeleton& sk, const std::string& name) {
  std::vector<Vector3d> pose(static_cast<size_t>(sk.num_joints()), Vector3d::Zero());
  auto set = [&](const std::string& joint, const Vector3d& deg) {
    const int j = sk.find(joint);
    if (j < 0) {
      std::string known;
      for (const auto& n : sk.names) known += (known.empty() ? "" : ", ") + n;
      throw InvalidInputError(fmt::format("pose: unknown joint '{}' (joints: {})", joint, known));
    }
    pose[static_cast<size_t>(j)] = deg * kPi / 180.0;
  };
  if (name == "a" || name == "A") return pose;
  if (name == "t" || name == "T") {
    set("left_shoulder", {0, 0, 45});
    set("right_shoulder", {0, 0, -45});
    set("left_hip", {0, 0, -4});
    set("right_hip", {0, 0, 4});
    return pose;
  }
  if (name.size() > 5 && name.substr(name.size() - 5) == ".json") {
    std::ifstream in(name);
    if (!in) throw IoError(fmt::format("{}: cannot open pose file", name));
    nlohmann::json j;
    try {
      in >> j;
    } catch (const std::exception& e) {
      throw InvalidInputError(fmt::format("{}: not valid JSON ({})", name, e.what()));
    }
    if (!j.is_object()) throw InvalidInputError(fmt::format("{}: expected an object of joint rotations", name));
    for (auto it = j.begin(); it != j.end(); ++it) {
      const auto& v = it.value();
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
        throw InvalidInputError(
            fmt::format("{}: joint '{}' needs [rx, ry, rz] in degrees", name, it.key()));
      }
      set(it.key(), Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()));
    }
    return pose;
  }
  throw InvalidInputError(fmt::format("unknown pose '{}' (expected a, t or a .json file)", name));
}

MatX3d pose_vertices(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3d>& J,
                     const std::vector<int>& parents, const Eigen::Ref<const Eigen::MatrixXd>& W,
                     const std::vector<Vector3d>& pose) {
  std::vector<Eigen::Matrix3d> R;
  for (const auto& r : pose) R.push_back(rodrigues(r));
  const auto G = forward_kinematics(J, parents, R);
  return linear_blend_skinning(V, W, skinning_transforms(J, G));
}

}  // namespace gg::body
