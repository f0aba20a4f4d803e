#include "gg/mesh/units.h"

#include <array>
#include <cctype>
#include <cmath>
#include <limits>

#include "gg/core/errors.h"

namespace gg {

double metres_per_unit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre: return 1.0;
    case LengthUnit::kDecimetre: return 0.1;
    case LengthUnit::kCentimetre: return 0.01;
    case LengthUnit::kMillimetre: return 0.001;
  }
  return 1.0;
}

std::string_view unit_name(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre: return "m";
    case LengthUnit::kDecimetre: return "dm";
    case LengthUnit::kCentimetre: return "cm";
    case LengthUnit::kMillimetre: return "mm";
  }
  return "m";
}

std::optional<LengthUnit> parse_unit(std::string_view text) {
  std::string t;
  for (char c : text) t.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (t == "m" || t == "metre" || t == "metres" || t == "meter" || t == "meters")
    return LengthUnit::kMetre;
  if (t == "dm" || t == "decimetre" || t == "decimetres" || t == "decimeter" || t == "decimeters")
    return LengthUnit::kDecimetre;
  if (t == "cm" || t == "centimetre" || t == "centimetres" || t == "centimeter" ||
      t == "centimeters")
    return LengthUnit::kCentimetre;
  if (t == "mm" || t == "millimetre" || t == "millimetres" || t == "millimeter" ||
      t == "millimeters")
    return LengthUnit::kMillimetre;
  return std::nullopt;
}

LengthUnit infer_unit_from_extent(double longest_side, bool* plausible) {
  constexpr double kTypical = 0.8, kMin = 0.05, kMax = 5.0;
  constexpr std::array<LengthUnit, 4> kUnits = {LengthUnit::kMetre, LengthUnit::kDecimetre,
                                                LengthUnit::kCentimetre, LengthUnit::kMillimetre};
  if (plausible) *plausible = false;
  if (!std::isfinite(longest_side) || longest_side <= 0.0) return LengthUnit::kMetre;
  LengthUnit best = LengthUnit::kMetre;
  double best_distance = std::numeric_limits<double>::infinity();
  for (LengthUnit u : kUnits) {  // strict < keeps the larger unit on a tie
    const double distance = std::abs(std::log(longest_side * metres_per_unit(u) / kTypical));
    if (distance < best_distance) {
      best_distance = distance;
      best = u;
    }
  }
  const double metres = longest_side * metres_per_unit(best);
  if (metres < kMin || metres > kMax) return LengthUnit::kMetre;
  if (plausible) *plausible = true;
  return best;
}

UnitChoice choose_unit(const std::string& given, double longest_side, const std::string& option) {
  UnitChoice c;
  if (!given.empty()) {
    const auto u = parse_unit(given);
    if (!u)
      throw InvalidInputError(option + ": unknown unit '" + given + "' (use m, dm, cm or mm)");
    c.unit = *u;
    c.inferred = false;
    return c;
  }
  c.unit = infer_unit_from_extent(longest_side, &c.plausible);
  return c;
}

}  // namespace gg
