#include "gg/body/body_shape.h"

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::body {

const std::vector<ShapeParameter>& shape_parameters() {
  static const std::vector<ShapeParameter> params = {
      {"height", &BodyShape::height, 1.40, 2.10, "floor to the top of the head"},
      {"shoulder_width", &BodyShape::shoulder_width, 0.28, 0.52, "distance between the shoulder joints"},
      {"chest_girth", &BodyShape::chest_girth, 0.70, 1.40, "torso girth at chest level"},
      {"waist_girth", &BodyShape::waist_girth, 0.55, 1.40, "torso girth at the waist"},
      {"hip_girth", &BodyShape::hip_girth, 0.75, 1.45, "torso girth at the hips"},
      {"arm_length", &BodyShape::arm_length, 0.42, 0.72, "shoulder joint to wrist joint"},
      {"leg_length", &BodyShape::leg_length, 0.60, 1.05, "hip joint to ankle joint"},
  };
  return params;
}

void set_shape_parameter(BodyShape& shape, std::string_view name, double value) {
  for (const auto& p : shape_parameters()) {
    if (p.name != name) continue;
    if (!(value >= p.min && value <= p.max)) {
      throw InvalidInputError(fmt::format("body parameter {}: {} m is outside [{}, {}] m", name,
                                          value, p.min, p.max));
    }
    shape.*p.member = value;
    return;
  }
  std::string known;
  for (const auto& p : shape_parameters()) known += (known.empty() ? "" : ", ") + p.name;
  throw InvalidInputError(fmt::format("unknown body parameter '{}' (known: {})", name, known));
}

std::vector<double> shape_to_vector(const BodyShape& shape) {
  std::vector<double> x;
  for (const auto& p : shape_parameters()) x.push_back(shape.*p.member);
  return x;
}

BodyShape shape_from_vector(const std::vector<double>& x) {
  BodyShape s;
  const auto& ps = shape_parameters();
  for (size_t i = 0; i < ps.size() && i < x.size(); ++i) s.*ps[i].member = x[i];
  return s;
}

}  // namespace gg::body
