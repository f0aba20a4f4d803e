// Sewing patterns: panels as closed 2D outlines of straight, Bezier and circular-arc edges in
// centimetres, stitches between pairs of edges, and each panel's 3D placement. The JSON format is
// documented in docs/PATTERNS.md; parse_pattern validates strictly and names panel and edge.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace gg::templates {

enum class EdgeType { kLine, kQuadratic, kCubic, kArc };

// One edge of an outline. It runs from `start` to the start of the next edge of its panel (the
// last edge closes the loop). Quadratic: one control point; cubic: two; arc: `control[0]` is a
// point the circular arc passes through (strictly between its ends).
struct PanelEdge {
  std::string label;
  EdgeType type = EdgeType::kLine;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // cm
  std::vector<Eigen::Vector2d> control;             // cm
};

// Rigid placement of a panel: its 2D point (x, y) goes to R (x, y, 0) + translation, where R
// rotates by rotation_deg about X, then Y, then Z (R = Rz Ry Rx). The panel's outside faces
// R (0, 0, 1), so an outline runs counter-clockwise seen from outside the garment.
struct Placement {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // cm
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation() const;
};

struct Panel {
  std::string name;
  std::vector<PanelEdge> edges;  // counter-clockwise, at least 2
  Placement placement;
};

struct EdgeRef {
  int panel = -1, edge = -1;
};

// Sews edge a to edge b. Opposite orientation (the default, for two panels facing away from each
// other): a's start meets b's end. Same: a's start meets b's start.
struct Stitch {
  EdgeRef a, b;
  bool same_direction = false;
};

struct Pattern {
  std::string name;
  std::vector<Panel> panels;
  std::vector<Stitch> stitches;
};

// The point of edge e of panel p at arc-length fraction u in [0, 1] (cm).
Eigen::Vector2d edge_point(const Panel& panel, int edge, double u);
// Length of an edge (cm), from a dense polyline.
double edge_length(const Panel& panel, int edge);
// Dense polyline of an edge (`samples` + 1 points, at equal parameter steps, not arc length).
std::vector<Eigen::Vector2d> edge_polyline(const Panel& panel, int edge, int samples = 64);

// Parses and validates a pattern. Throws InvalidInputError "<source>: <what>" naming the panel
// and edge (e.g. "shirt.json: panel 'front' edge 'hem' (#0): cubic edge needs 2 control
// points"). Checks: known keys only, units "cm", unique panel names and edge labels, finite
// coordinates, no zero-length edges, non-degenerate arcs, simple counter-clockwise outlines,
// stitches between existing distinct edges, each edge stitched at most once, stitched lengths
// within 25% of each other.
Pattern parse_pattern(const nlohmann::json& j, const std::string& source);
Pattern read_pattern(const std::string& path);
// Validates an in-memory pattern with the same checks (library patterns go through it too).
void validate_pattern(const Pattern& pattern, const std::string& source);
nlohmann::json pattern_to_json(const Pattern& pattern);

// The pattern drawn as an SVG document: panels laid out side by side in cm, edges coloured by
// stitched/open, labels at the edge midpoints.
std::string pattern_to_svg(const Pattern& pattern);

}  // namespace gg::templates
