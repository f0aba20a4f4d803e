#include "gg/mesh/units.h"

#include <array>
#include <cctype>
#include <cmath>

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
  constexpr double kMin = 0.1, kMax = 3.5;
  constexpr std::array<LengthUnit, 4> kOrder = {LengthUnit::kMetre, LengthUnit::kCentimetre,
                                                LengthUnit::kDecimetre, LengthUnit::kMillimetre};
  if (std::isfinite(longest_side) && longest_side > 0.0) {
    for (LengthUnit u : kOrder) {
      const double metres = longest_side * metres_per_unit(u);
      if (metres >= kMin && metres <= kMax) {
        if (plausible) *plausible = true;
        return u;
      }
    }
  }
  if (plausible) *plausible = false;
  return LengthUnit::kMetre;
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
