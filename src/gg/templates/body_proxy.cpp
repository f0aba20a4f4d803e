#include "gg/templates/body_proxy.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "gg/body/parametric_body.h"

namespace gg::templates {

namespace {
// Signed distance to the convex hull of two balls (a, ra) and (b, rb), a round cone (exact;
// after Inigo Quilez's formulation with a single square root per branch).
double round_cone(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra, double rb) {
  const Eigen::Vector3d ba = b - a;
  const double l2 = ba.squaredNorm();
  if (l2 < 1e-18) return (p - a).norm() - std::max(ra, rb);
  const double rr = ra - rb, a2 = l2 - rr * rr, il2 = 1.0 / l2;
  const Eigen::Vector3d pa = p - a;
  const double y = pa.dot(ba), z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm(), y2 = y * y * l2, z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
  const auto sgn = [](double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; };
  if (sgn(z) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - rb;
  if (sgn(y) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - ra;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - ra;
}
}  // namespace

struct BodyProxyField::Impl {
  BodyProxy proxy;
  body::BodyImplicit body;
  Eigen::Vector3d offset;  // body point = garment point (m) + offset
  double clip_x = 0, hip_level = 0;
  explicit Impl(const BodyProxy& p) : proxy(p), body(p.shape, {1.0, 1.0, 1.0}) {}
};

BodyProxyField::BodyProxyField(const BodyProxy& proxy) : impl_(std::make_unique<Impl>(proxy)) {
  Impl& m = *impl_;
  const body::Skeleton& sk = m.body.skeleton();
  const auto levels = m.body.girth_levels();  // chest, waist, hip heights
  const double y_body = proxy.anchor == BodyProxy::Anchor::kNeck ? sk.J(sk.find("neck"), 1) : levels[1];
  const Eigen::Vector2d c = m.body.torso_centre(levels[0]);
  m.offset = Eigen::Vector3d(c.x(), y_body - proxy.anchor_y / 100.0, c.y());
  m.hip_level = levels[2];
  // Arms: everything beyond the shoulder joints and the widest torso section.
  m.clip_x = std::max({0.5 * proxy.shape.shoulder_width, proxy.shape.hip_girth / 5.0, proxy.shape.chest_girth / 5.0});
}
BodyProxyField::~BodyProxyField() = default;
BodyProxyField::BodyProxyField(BodyProxyField&&) noexcept = default;

double BodyProxyField::operator()(const Eigen::Vector3d& p) const {
  const Impl& m = *impl_;
  Eigen::Vector3d q = p + m.offset;
  const double y = p.y() * 100.0;  // cm, garment frame
  if (!m.proxy.cut_below) q.y() = std::max(q.y(), m.hip_level);  // the hip section continued down
  double d = std::max(m.body(q), std::abs(q.x()) - m.clip_x);
  // The cut faces are kSteep times steeper than a distance, so that eroding the field (the
  // solver's inset, which grows the body back from its axes) moves them by a third of the inset
  // only: a cut face moving with the full inset sweeps through the cloth as the body grows (a
  // waistband pushed up, a crotch pushed down, the garment sliding off).
  constexpr double kSteep = 3.0;
  d = std::max(d, kSteep * (y - m.proxy.top_y) / 100.0);
  if (m.proxy.cut_below) d = std::max(d, kSteep * (m.proxy.bottom_y - y) / 100.0);
  for (const ProxyLimb& l : m.proxy.limbs)
    d = std::min(d, round_cone(p, l.a / 100.0, l.b / 100.0, l.ra / 100.0, l.rb / 100.0));
  return d;
}

sim::BodySdf body_proxy_sdf(const BodyProxy& proxy, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell) {
  const BodyProxyField field(proxy);
  sim::BodySdfOptions o;
  o.cell = cell;
  o.padding_cells = 2;
  return sim::BodySdf::from_field([&](const Eigen::Vector3d& p) { return field(p); }, lo, hi, o);
}

}  // namespace gg::templates
