// Length units of garment and body files. Mesh files rarely say their unit: artist templates come
// in centimetres (DiffAvatar-style), decimetres or metres, and scans in millimetres. Every command
// that needs metres (generate, fit, simulate, resize) uses the one inference rule here, so the same
// file is read the same way everywhere.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace gg {

enum class LengthUnit { kMetre, kDecimetre, kCentimetre, kMillimetre };

// Metres per unit: 1, 0.1, 0.01, 0.001.
double metres_per_unit(LengthUnit unit);

// "m", "dm", "cm", "mm".
std::string_view unit_name(LengthUnit unit);

// Parses "m", "dm", "cm" or "mm" (also "metre(s)", "meter(s)", ...); nullopt for anything else.
std::optional<LengthUnit> parse_unit(std::string_view text);

// The unit a garment or body of the given longest bounding-box side (in file units) is most
// plausibly in: the one of m, dm, cm, mm that brings the longest side closest, on a log scale, to
// 0.8 m (a typical garment; bodies are 1.5-1.9 m). So up to 2.53 file units reads as metres, up to
// 25.3 as decimetres (a 1.7 m body in dm), up to 253 as centimetres, above as millimetres. When even
// the best unit leaves the side outside 0.05-5 m, or it is not finite and positive, the answer is
// metres and `plausible` (if given) is false.
LengthUnit infer_unit_from_extent(double longest_side, bool* plausible = nullptr);

// How the unit of a file was decided, for reports: the unit plus "given" or "inferred".
struct UnitChoice {
  LengthUnit unit = LengthUnit::kMetre;
  bool inferred = true;   // false when the user gave it
  bool plausible = true;  // false when inference found no plausible unit (metres assumed)
};

// `given` (empty = infer) is a unit name as accepted by parse_unit; throws InvalidInputError naming
// `option` when it is not one.
UnitChoice choose_unit(const std::string& given, double longest_side, const std::string& option);

}  // namespace gg
