// Shape parameters of garmentgen's own body, in metres, with their defaults and plausible ranges.
// Girths are tape measurements (convex hull perimeter) of the horizontal torso section at the
// chest, waist and hip levels; lengths are along the skeleton's bones.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace gg::body {

struct BodyShape {
  double height = 1.70;          // floor (soles at y = 0) to the top of the head
  double shoulder_width = 0.38;  // distance between the two shoulder joints
  double chest_girth = 0.96;     // torso girth at chest level (just below the armpits)
  double waist_girth = 0.80;     // torso girth at the waist (narrowest, above the navel)
  double hip_girth = 0.98;       // torso girth at the hips (around the buttocks)
  double arm_length = 0.56;      // shoulder joint to wrist joint
  double leg_length = 0.80;      // hip joint to ankle joint
};

struct ShapeParameter {
  std::string name;
  double BodyShape::*member;
  double min, max;
  std::string description;
};

// The parameters in a fixed order (the order of shape vectors in fitting).
const std::vector<ShapeParameter>& shape_parameters();

// Sets parameter `name` (as listed by shape_parameters) to `value`; throws InvalidInputError for
// unknown names and values outside the range.
void set_shape_parameter(BodyShape& shape, std::string_view name, double value);

// The shape as a vector in shape_parameters() order, and back.
std::vector<double> shape_to_vector(const BodyShape& shape);
BodyShape shape_from_vector(const std::vector<double>& x);

}  // namespace gg::body
