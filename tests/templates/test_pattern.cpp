#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gg/core/errors.h"
#include "gg/mesh/topology.h"
#include "gg/templates/pattern.h"
#include "gg/templates/sew_pattern.h"

namespace {
using namespace gg::templates;
using nlohmann::json;

// Two squares (front and back) stitched along three sides: a bag with one opening.
json bag() {
  auto square = [](const std::string& name, double rot) {
    return json{{"name", name},
                {"edges", json::array({{{"label", "bottom"}, {"start", {-20, 0}}},
                                       {{"label", "right"}, {"start", {20, 0}}},
                                       {{"label", "top"}, {"type", "quadratic"}, {"start", {20, 30}}, {"control", {{0, 26}}}},
                                       {{"label", "left"}, {"start", {-20, 30}}}})},
                {"placement", {{"translation", {0, 0, 0}}, {"rotation", {0, rot, 0}}}}};
  };
  json j = {{"name", "bag"}, {"units", "cm"}, {"panels", json::array({square("front", 0), square("back", 180)})}};
  j["stitches"] = json::array({{{"a", {{"panel", "front"}, {"edge", "bottom"}}}, {"b", {{"panel", "back"}, {"edge", "bottom"}}}},
                               {{"a", {{"panel", "front"}, {"edge", "right"}}}, {"b", {{"panel", "back"}, {"edge", "left"}}}},
                               {{"a", {{"panel", "front"}, {"edge", "left"}}}, {"b", {{"panel", "back"}, {"edge", "right"}}}}});
  return j;
}

std::string error_of(const json& j) {
  try {
    parse_pattern(j, "bag.json");
  } catch (const gg::InvalidInputError& e) {
    return e.what();
  }
  return "";
}

TEST(Pattern, ParsesAndRoundTrips) {
  const Pattern p = parse_pattern(bag(), "bag.json");
  ASSERT_EQ(p.panels.size(), 2u);
  EXPECT_EQ(p.stitches.size(), 3u);
  EXPECT_EQ(p.panels[0].edges[2].type, EdgeType::kQuadratic);
  const Pattern q = parse_pattern(pattern_to_json(p), "again");
  EXPECT_EQ(pattern_to_json(q), pattern_to_json(p));
  EXPECT_NE(pattern_to_svg(p).find("<svg"), std::string::npos);
}

TEST(Pattern, ErrorsNamePanelAndEdge) {
  json j = bag();
  j["panels"][0]["edges"][2]["type"] = "cubic";
  EXPECT_NE(error_of(j).find("panel 'front' edge 'top' (#2): a cubic edge needs 2 control points"), std::string::npos) << error_of(j);
  j = bag();
  j["panels"][1]["edges"][1]["label"] = "bottom";
  j["stitches"] = json::array();
  EXPECT_NE(error_of(j).find("panel 'back' edge 'bottom' (#1): label used twice"), std::string::npos) << error_of(j);
  j = bag();
  j["panels"][0]["edges"][1]["start"] = {-20, 0};
  EXPECT_NE(error_of(j).find("zero length"), std::string::npos) << error_of(j);
  j = bag();
  j["panels"][0]["edges"][2]["control"] = {{0, -40}};  // the top dips through the bottom
  EXPECT_NE(error_of(j).find("must not intersect itself"), std::string::npos) << error_of(j);
  j = bag();
  std::swap(j["panels"][0]["edges"][1]["start"], j["panels"][0]["edges"][3]["start"]);  // clockwise
  EXPECT_NE(error_of(j).find("panel 'front'"), std::string::npos) << error_of(j);
  j = bag();
  j["stitches"][0]["b"]["edge"] = "hem";
  EXPECT_NE(error_of(j).find("panel 'back' has no edge 'hem'"), std::string::npos) << error_of(j);
  j = bag();
  j["stitches"][1]["b"]["edge"] = "bottom";
  EXPECT_NE(error_of(j).find("is already stitched"), std::string::npos) << error_of(j);
  j = bag();
  j["panels"][0]["colour"] = "red";
  EXPECT_NE(error_of(j).find("unknown key 'colour'"), std::string::npos) << error_of(j);
  j = bag();
  j["panels"][0]["edges"][0]["type"] = "arc";
  j["panels"][0]["edges"][0]["through"] = {0, 0};
  EXPECT_NE(error_of(j).find("on the line between its ends"), std::string::npos) << error_of(j);
  j = bag();
  j["units"] = "inch";
  EXPECT_NE(error_of(j).find("units"), std::string::npos);
}

TEST(Pattern, ArcPassesThroughItsPoint) {
  Panel p;
  p.edges = {{"a", EdgeType::kArc, {-10, 0}, {{0, -4}}}, {"b", EdgeType::kLine, {10, 0}, {}}, {"c", EdgeType::kLine, {0, 10}, {}}};
  const auto pl = edge_polyline(p, 0, 400);
  double best = 1e9;
  for (const auto& q : pl) best = std::min(best, (q - Eigen::Vector2d(0, -4)).norm());
  EXPECT_LT(best, 0.05);
  EXPECT_NEAR(pl.front().x(), -10, 1e-9);
  EXPECT_NEAR(pl.back().x(), 10, 1e-9);
  // Arc length fractions: the middle of a symmetric arc is its through point.
  EXPECT_LT((edge_point(p, 0, 0.5) - Eigen::Vector2d(0, -4)).norm(), 0.05);
}

TEST(Pattern, StitchedEdgesShareVerticesEvenWhenLengthsDiffer) {
  json j = bag();
  j["panels"][1]["edges"][2]["control"] = {{0, 33}};  // the back's top differs; it is not stitched
  j["panels"][1]["edges"][1]["start"] = {22, 0};      // the back is wider: bottoms 40 and 42 cm
  const Pattern p = parse_pattern(j, "bag.json");
  SewOptions o;
  o.mesh.particle_distance = 3.0;
  const SewnGarment g = sew_pattern(p, o);
  const auto t = gg::analyze_topology(g.mesh.V, g.mesh.F);
  EXPECT_TRUE(t.nonmanifold_edges.empty());
  EXPECT_EQ(t.boundary_loops.size(), 1u);  // only the top stays open
  EXPECT_EQ(t.components.count, 1);
  EXPECT_EQ(g.mesh.group_names, (std::vector<std::string>{"front", "back"}));
}

}  // namespace
