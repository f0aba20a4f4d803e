// The parametric garment library: sewing patterns built from body measurements (cm), each with
// documented defaults for an adult and ranges, and the template mesh sewn from them.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gg/templates/body_proxy.h"
#include "gg/templates/pattern.h"
#include "gg/templates/sew_pattern.h"

namespace gg::templates {

struct GarmentParameter {
  std::string name;
  double value = 0, min = 0, max = 0;  // default and range (cm, or degrees for angles)
  std::string description;
};

using ParameterValues = std::map<std::string, double>;

struct GarmentKind {
  std::string name;         // e.g. "t-shirt"
  std::string kind;         // top, dress, skirt, trousers, poncho, jacket
  std::string description;
  int openings = 0;         // boundary loops of the sewn template
  std::vector<GarmentParameter> parameters;
  RestShapeOptions rest;    // how the rest shape is rounded out
  Pattern (*make)(const ParameterValues& values) = nullptr;  // every parameter present
  // The body-sized proxy the rest shape is relaxed around (sized from the same measurements,
  // placed in the pattern's flat placement); nullptr: none.
  BodyProxy (*proxy)(const ParameterValues& values) = nullptr;
};

// Every garment of the library, in a fixed order.
const std::vector<GarmentKind>& garment_library();
// The garment called `name`, or nullptr.
const GarmentKind* find_garment(const std::string& name);

// The parameter of `kind` called `name`, or nullptr.
const GarmentParameter* find_parameter(const GarmentKind& kind, const std::string& name);

// Defaults overridden by `values`. Throws UsageError naming the parameter for unknown names and
// values outside the documented range.
ParameterValues resolve_parameters(const GarmentKind& kind, const ParameterValues& values);

// The pattern of garment `kind` for the given parameters (resolved first).
Pattern make_pattern(const GarmentKind& kind, const ParameterValues& values = {});

// The garment sewn into a template (metres, Y up, +Z front, panel groups, UVs), its rest shape
// relaxed around the kind's body proxy.
SewnGarment make_garment(const GarmentKind& kind, const ParameterValues& values = {},
                         double particle_distance_cm = 2.0);

}  // namespace gg::templates
