// A body-sized proxy for a garment's rest shape: garmentgen's parametric body (gg/body) sized
// from the garment's measurements and cut to a dress form (torso only, the hip section continued
// downward), with arms and legs as tapered limbs along the garment's own sleeves and legs.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gg/body/body_shape.h"
#include "gg/sim/body_sdf.h"

namespace gg::templates {

// A tapered limb (the convex hull of two balls), in the garment's flat placement (cm).
struct ProxyLimb {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double ra = 0, rb = 0;  // cm, radii at a and b
};

struct BodyProxy {
  enum class Anchor { kNeck, kWaist };
  body::BodyShape shape;  // metres; the torso's girths and shoulder width are what matter
  // The body's neck (the top of its torso at the shoulder joints) or its waist goes to height
  // anchor_y (cm) of the garment's flat placement, centred on x = 0 and z = 0 there.
  Anchor anchor = Anchor::kNeck;
  double anchor_y = 0;
  // The torso is cut above top_y and, when cut_below is set, below bottom_y (cm, garment frame;
  // legwear: the legs are then limbs); otherwise the body's hip section continues downward.
  double top_y = 1e9, bottom_y = -1e9;
  bool cut_below = false;
  std::vector<ProxyLimb> limbs;
};

// The proxy as a field on the garment's frame (metres): signed distance (about Euclidean near the
// surface, negative inside), for the cloth simulator's collider.
class BodyProxyField {
 public:
  explicit BodyProxyField(const BodyProxy& proxy);
  ~BodyProxyField();
  BodyProxyField(BodyProxyField&&) noexcept;
  double operator()(const Eigen::Vector3d& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The field sampled on a grid of `cell` metres over the box [lo, hi] (metres, garment frame).
sim::BodySdf body_proxy_sdf(const BodyProxy& proxy, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                            double cell = 0.012);

}  // namespace gg::templates
