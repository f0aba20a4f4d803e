#include "gg/sim/resize.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::sim {
namespace {

// Perimeter of the convex hull (Andrew's monotone chain) of 2D points.
double hull_perimeter(std::vector<Eigen::Vector2d> p) {
  if (p.size() < 2) return 0;
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  double per = 0;
  for (std::size_t i = 0; i < h.size(); ++i) per += (h[(i + 1) % h.size()] - h[i]).norm();
  return per;
}

double girth_at(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F, double y) {
  std::vector<Eigen::Vector2d> pts;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = V.row(F(f, k)), b = V.row(F(f, (k + 1) % 3));
      if ((a.y() - y) * (b.y() - y) > 0 || a.y() == b.y()) continue;
      const double t = (y - a.y()) / (b.y() - a.y());
      const Eigen::Vector3d q = a + t * (b - a);
      pts.emplace_back(q.x(), q.z());
    }
  return hull_perimeter(std::move(pts));
}

}  // namespace

GarmentMeasures measure_garment(const Eigen::Ref<const MatX3d>& V,
                                const Eigen::Ref<const MatX3i>& F) {
  GarmentMeasures m;
  const Eigen::Vector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  m.length = hi.y() - lo.y();
  m.width = hi.x() - lo.x();
  m.chest = girth_at(V, F, hi.y() - 0.25 * m.length);
  m.hem = girth_at(V, F, lo.y() + 0.02 * m.length);
  return m;
}

std::map<std::string, double> parse_measures(const std::string& text, const std::string& option) {
  std::map<std::string, double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    std::size_t used = 0;
    double value = 0;
    bool ok = eq != std::string::npos && eq > 0;
    if (ok) {
      try {
        value = std::stod(item.substr(eq + 1), &used);
      } catch (const std::exception&) {
        ok = false;
      }
      ok = ok && used == item.size() - eq - 1;
    }
    if (!ok) {
      throw InvalidInputError(fmt::format(
          "{}: '{}' is not NAME=METRES (e.g. chest=0.96,length=0.70)", option, item));
    }
    out[item.substr(0, eq)] = value;
  }
  if (out.empty()) throw InvalidInputError(option + ": no measures given");
  return out;
}

Eigen::Vector3d scale_for_measures(const GarmentMeasures& cur,
                                   const std::map<std::string, double>& targets) {
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  auto ratio = [&](const std::string& name, double current) {
    const double target = targets.at(name);
    if (!(target > 0) || !std::isfinite(target)) {
      throw InvalidInputError(fmt::format("--measure: {} must be a positive length in metres", name));
    }
    if (!(current > 0)) {
      throw InvalidInputError(fmt::format("--measure: the garment has no measurable {}", name));
    }
    return target / current;
  };
  for (const auto& [name, value] : targets) {
    (void)value;
    if (name != "chest" && name != "hem" && name != "length" && name != "width") {
      throw InvalidInputError(fmt::format(
          "--measure: unknown measure '{}' (expected chest, hem, length or width)", name));
    }
  }
  if (targets.count("chest") && targets.count("hem")) {
    throw InvalidInputError("--measure: give chest or hem, not both (both scale the girth)");
  }
  if (targets.count("chest")) s.x() = s.z() = ratio("chest", cur.chest);
  if (targets.count("hem")) s.x() = s.z() = ratio("hem", cur.hem);
  if (targets.count("width")) {
    s.x() = ratio("width", cur.width);
    if (!targets.count("chest") && !targets.count("hem")) s.z() = s.x();
  }
  if (targets.count("length")) s.y() = ratio("length", cur.length);
  return s;
}

MatX3d scale_about_centre(const Eigen::Ref<const MatX3d>& V, const Eigen::Vector3d& scale) {
  const Eigen::RowVector3d c = 0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff());
  MatX3d out = V;
  for (int i = 0; i < V.rows(); ++i) {
    out.row(i) = c + (V.row(i) - c).cwiseProduct(scale.transpose());
  }
  return out;
}

}  // namespace gg::sim
