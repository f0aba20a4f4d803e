#include "gg/body/joint_limits.h"

#include <numbers>
#include <string>

namespace gg::body {
namespace {

JointLimit deg(double x, double y, double z, double weight) {
  constexpr double k = std::numbers::pi / 180.0;
  JointLimit l;
  l.hi = Eigen::Vector3d(x, y, z) * k;
  l.lo = -l.hi;
  l.prior_weight = weight;
  return l;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

JointLimit joint_limit(std::string_view name) {
  // The spine segments: a little bend, hardly any twist (ranges of one vertebral segment group,
  // well inside what a standing person shows), held firmly at rest.
  if (name == "chest" || name.substr(0, 5) == "spine") return deg(15, 8, 10, 20);
  // Neck and head: a garment barely touches them (a collar at most), so they stay near upright;
  // with 25/25/20 degrees a generated T-shirt's narrow neck opening tipped the head to its limits.
  if (name == "neck" || name == "head") return deg(10, 10, 8, 20);
  if (ends_with(name, "_clavicle") || ends_with(name, "_collar")) return deg(15, 15, 15, 5);
  // Legs: a standing stance (a long top or a dress would otherwise spread them into its hem).
  if (ends_with(name, "_shoulder")) return deg(70, 70, 80, 1);
  if (ends_with(name, "_elbow")) return deg(90, 120, 90, 1);
  if (ends_with(name, "_hip")) return deg(30, 10, 8, 10);
  if (ends_with(name, "_knee")) return deg(45, 5, 5, 5);
  return {};
}

}  // namespace gg::body
