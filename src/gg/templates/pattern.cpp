#include "gg/templates/pattern.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>

#include <Eigen/Geometry>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "gg/core/errors.h"

namespace gg::templates {
namespace {

using P2 = Eigen::Vector2d;
using nlohmann::json;

double cross2(const P2& a, const P2& b) { return a.x() * b.y() - a.y() * b.x(); }

const P2& edge_end(const Panel& p, int e) {
  return p.edges[(e + 1) % p.edges.size()].start;
}

// Point of the edge at its own parameter t in [0, 1] (not arc length).
P2 edge_param_point(const Panel& p, int e, double t) {
  const PanelEdge& E = p.edges[e];
  const P2 a = E.start, b = edge_end(p, e);
  switch (E.type) {
    case EdgeType::kLine:
      return a + t * (b - a);
    case EdgeType::kQuadratic: {
      const P2& c = E.control[0];
      return (1 - t) * (1 - t) * a + 2 * (1 - t) * t * c + t * t * b;
    }
    case EdgeType::kCubic: {
      const P2 &c0 = E.control[0], &c1 = E.control[1];
      const double s = 1 - t;
      return s * s * s * a + 3 * s * s * t * c0 + 3 * s * t * t * c1 + t * t * t * b;
    }
    case EdgeType::kArc: {
      // Circle through a, m, b; the sweep from a to b that passes m.
      const P2& m = E.control[0];
      const double d = 2 * cross2(m - a, b - a);
      const double am = (m - a).squaredNorm(), ab = (b - a).squaredNorm();
      // Centre relative to a: solves |c|^2 = 2 c.(m-a) ... for both chords.
      const P2 u = m - a, v = b - a;
      const P2 c = a + P2(v.y() * am - u.y() * ab, u.x() * ab - v.x() * am) / d;
      const double r = (a - c).norm();
      const double t0 = std::atan2(a.y() - c.y(), a.x() - c.x());
      auto sweep_to = [&](const P2& q) {
        double s = std::atan2(q.y() - c.y(), q.x() - c.x()) - t0;
        // m and b on the same side: orientation of (a, m, b) gives the direction.
        // (a, m, b) counter-clockwise (d > 0): the arc runs counter-clockwise around c.
        if (d > 0) {
          while (s <= 0) s += 2 * std::numbers::pi;
          while (s > 2 * std::numbers::pi) s -= 2 * std::numbers::pi;
        } else {
          while (s >= 0) s -= 2 * std::numbers::pi;
          while (s < -2 * std::numbers::pi) s += 2 * std::numbers::pi;
        }
        return s;
      };
      const double sb = sweep_to(b);
      const double ang = t0 + t * sb;
      return c + r * P2(std::cos(ang), std::sin(ang));
    }
  }
  return a;
}

struct ArcTable {
  std::vector<P2> pts;
  std::vector<double> cum;  // cumulative length
};

ArcTable arc_table(const Panel& p, int e, int n = 256) {
  ArcTable t;
  t.pts.reserve(n + 1);
  t.cum.reserve(n + 1);
  for (int i = 0; i <= n; ++i) {
    t.pts.push_back(edge_param_point(p, e, double(i) / n));
    t.cum.push_back(i == 0 ? 0.0 : t.cum.back() + (t.pts[i] - t.pts[i - 1]).norm());
  }
  return t;
}

bool segments_cross(const P2& a, const P2& b, const P2& c, const P2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

std::string edge_name(const Panel& p, int e) {
  return fmt::format("panel '{}' edge '{}' (#{})", p.name, p.edges[e].label, e);
}

P2 read_point(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    throw InvalidInputError(where + ": expected a point [x, y] in cm");
  const P2 p(j[0].get<double>(), j[1].get<double>());
  if (!p.allFinite()) throw InvalidInputError(where + ": coordinates must be finite");
  return p;
}

Eigen::Vector3d read_vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw InvalidInputError(where + ": expected [x, y, z]");
  const Eigen::Vector3d v(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  if (!v.allFinite()) throw InvalidInputError(where + ": values must be finite");
  return v;
}

void only_keys(const json& j, const std::set<std::string>& keys, const std::string& where) {
  if (!j.is_object()) throw InvalidInputError(where + ": expected an object");
  for (const auto& [k, v] : j.items())
    if (!keys.count(k)) {
      std::string list;
      for (const auto& s : keys) list += (list.empty() ? "" : ", ") + s;
      throw InvalidInputError(fmt::format("{}: unknown key '{}' (known: {})", where, k, list));
    }
}

std::string read_string(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string() || j[key].get<std::string>().empty())
    throw InvalidInputError(fmt::format("{}: '{}' must be a non-empty string", where, key));
  return j[key].get<std::string>();
}

const char* type_name(EdgeType t) {
  switch (t) {
    case EdgeType::kLine: return "line";
    case EdgeType::kQuadratic: return "quadratic";
    case EdgeType::kCubic: return "cubic";
    case EdgeType::kArc: return "arc";
  }
  return "line";
}

}  // namespace

Eigen::Matrix3d Placement::rotation() const {
  const double k = std::numbers::pi / 180;
  return (Eigen::AngleAxisd(rotation_deg.z() * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rotation_deg.y() * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rotation_deg.x() * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::vector<P2> edge_polyline(const Panel& panel, int edge, int samples) {
  std::vector<P2> out;
  for (int i = 0; i <= samples; ++i) out.push_back(edge_param_point(panel, edge, double(i) / samples));
  return out;
}

double edge_length(const Panel& panel, int edge) { return arc_table(panel, edge).cum.back(); }

P2 edge_point(const Panel& panel, int edge, double u) {
  if (panel.edges[edge].type == EdgeType::kLine)
    return edge_param_point(panel, edge, std::clamp(u, 0.0, 1.0));
  const ArcTable t = arc_table(panel, edge);
  const double s = std::clamp(u, 0.0, 1.0) * t.cum.back();
  const auto it = std::lower_bound(t.cum.begin(), t.cum.end(), s);
  if (it == t.cum.begin()) return t.pts.front();
  if (it == t.cum.end()) return t.pts.back();
  const std::size_t i = it - t.cum.begin();
  const double seg = t.cum[i] - t.cum[i - 1];
  const double w = seg > 0 ? (s - t.cum[i - 1]) / seg : 0.0;
  // Refine on the curve's own parameter rather than the chord.
  return edge_param_point(panel, edge, (double(i - 1) + w) / double(t.pts.size() - 1));
}

void validate_pattern(const Pattern& pat, const std::string& source) {
  auto fail = [&](const std::string& what) { throw InvalidInputError(source + ": " + what); };
  if (pat.panels.empty()) fail("the pattern has no panels");
  std::set<std::string> names;
  for (const Panel& p : pat.panels) {
    if (p.name.empty()) fail("a panel has an empty name");
    if (!names.insert(p.name).second) fail(fmt::format("panel name '{}' is used twice", p.name));
    if (p.edges.size() < 2) fail(fmt::format("panel '{}': an outline needs at least 2 edges", p.name));
    std::set<std::string> labels;
    for (int e = 0; e < int(p.edges.size()); ++e) {
      const PanelEdge& E = p.edges[e];
      if (E.label.empty()) fail(fmt::format("panel '{}' edge #{}: empty label", p.name, e));
      if (!labels.insert(E.label).second)
        fail(fmt::format("{}: label used twice in the panel", edge_name(p, e)));
      const std::size_t need = E.type == EdgeType::kCubic ? 2 : E.type == EdgeType::kLine ? 0 : 1;
      if (E.control.size() != need)
        fail(fmt::format("{}: a {} edge needs {} control point{}, got {}", edge_name(p, e),
                         type_name(E.type), need, need == 1 ? "" : "s", E.control.size()));
      if (!E.start.allFinite()) fail(edge_name(p, e) + ": coordinates must be finite");
      for (const P2& c : E.control)
        if (!c.allFinite()) fail(edge_name(p, e) + ": coordinates must be finite");
      const P2 a = E.start, b = edge_end(p, e);
      if ((b - a).norm() < 1e-6) fail(edge_name(p, e) + ": the edge has zero length (start equals the next edge's start)");
      if (E.type == EdgeType::kArc) {
        const P2 m = E.control[0];
        if (std::abs(cross2(m - a, b - a)) < 1e-6 * (b - a).squaredNorm())
          fail(edge_name(p, e) + ": the arc's 'through' point is on the line between its ends");
      }
    }
    // Simple, counter-clockwise outline.
    std::vector<P2> poly;
    std::vector<int> owner;
    for (int e = 0; e < int(p.edges.size()); ++e) {
      const auto pl = edge_polyline(p, e, 48);
      for (std::size_t i = 0; i + 1 < pl.size(); ++i) poly.push_back(pl[i]), owner.push_back(e);
    }
    const int n = int(poly.size());
    double area = 0;
    for (int i = 0; i < n; ++i) area += cross2(poly[i], poly[(i + 1) % n]);
    for (int i = 0; i < n; ++i)
      for (int k = i + 2; k < n; ++k) {
        if (i == 0 && k == n - 1) continue;
        if (segments_cross(poly[i], poly[(i + 1) % n], poly[k], poly[(k + 1) % n]))
          fail(fmt::format("{} crosses {}: the outline must not intersect itself",
                           edge_name(p, owner[i]), edge_name(p, owner[k])));
      }
    if (area <= 0)
      fail(fmt::format("panel '{}': the outline runs clockwise (or has no area); list the edges "
                       "counter-clockwise as seen from outside the garment", p.name));
  }
  std::set<std::pair<int, int>> used;
  for (int s = 0; s < int(pat.stitches.size()); ++s) {
    const Stitch& st = pat.stitches[s];
    for (const EdgeRef& r : {st.a, st.b}) {
      if (r.panel < 0 || r.panel >= int(pat.panels.size()) || r.edge < 0 ||
          r.edge >= int(pat.panels[r.panel].edges.size()))
        fail(fmt::format("stitch #{}: refers to a missing panel or edge", s));
      if (!used.insert({r.panel, r.edge}).second)
        fail(fmt::format("stitch #{}: {} is already stitched", s, edge_name(pat.panels[r.panel], r.edge)));
    }
    const double la = edge_length(pat.panels[st.a.panel], st.a.edge);
    const double lb = edge_length(pat.panels[st.b.panel], st.b.edge);
    if (std::max(la, lb) > 1.25 * std::min(la, lb))
      fail(fmt::format("stitch #{}: {} ({:.1f} cm) and {} ({:.1f} cm) differ in length by more than 25%",
                       s, edge_name(pat.panels[st.a.panel], st.a.edge), la,
                       edge_name(pat.panels[st.b.panel], st.b.edge), lb));
  }
}

Pattern parse_pattern(const json& j, const std::string& source) {
  auto where = [&](const std::string& w) { return source + ": " + w; };
  only_keys(j, {"name", "units", "panels", "stitches"}, source);
  Pattern pat;
  pat.name = read_string(j, "name", source);
  if (j.contains("units") && j["units"] != "cm")
    throw InvalidInputError(where("'units' must be \"cm\""));
  if (!j.contains("panels") || !j["panels"].is_array() || j["panels"].empty())
    throw InvalidInputError(where("'panels' must be a non-empty array"));
  std::map<std::string, int> panel_index;
  for (std::size_t pi = 0; pi < j["panels"].size(); ++pi) {
    const json& jp = j["panels"][pi];
    const std::string pw = where(fmt::format("panel #{}", pi));
    only_keys(jp, {"name", "edges", "placement"}, pw);
    Panel p;
    p.name = read_string(jp, "name", pw);
    const std::string pn = where(fmt::format("panel '{}'", p.name));
    if (!jp.contains("edges") || !jp["edges"].is_array())
      throw InvalidInputError(pn + ": 'edges' must be an array");
    for (std::size_t ei = 0; ei < jp["edges"].size(); ++ei) {
      const json& je = jp["edges"][ei];
      std::string ew = fmt::format("{} edge #{}", pn, ei);
      only_keys(je, {"label", "type", "start", "control", "through"}, ew);
      PanelEdge e;
      e.label = read_string(je, "label", ew);
      ew = fmt::format("{} edge '{}' (#{})", pn, e.label, ei);
      const std::string type = je.contains("type") && je["type"].is_string() ? je["type"].get<std::string>() : "line";
      if (type == "line") e.type = EdgeType::kLine;
      else if (type == "quadratic") e.type = EdgeType::kQuadratic;
      else if (type == "cubic") e.type = EdgeType::kCubic;
      else if (type == "arc") e.type = EdgeType::kArc;
      else throw InvalidInputError(fmt::format("{}: unknown type '{}' (line, quadratic, cubic, arc)", ew, type));
      if (!je.contains("start")) throw InvalidInputError(ew + ": 'start' is missing");
      e.start = read_point(je["start"], ew + ": 'start'");
      if (e.type == EdgeType::kArc) {
        if (je.contains("control")) throw InvalidInputError(ew + ": an arc takes 'through', not 'control'");
        if (!je.contains("through")) throw InvalidInputError(ew + ": an arc needs a 'through' point");
        e.control.push_back(read_point(je["through"], ew + ": 'through'"));
      } else {
        if (je.contains("through")) throw InvalidInputError(ew + ": only arcs take 'through'");
        if (je.contains("control")) {
          if (!je["control"].is_array()) throw InvalidInputError(ew + ": 'control' must be an array of points");
          for (const json& c : je["control"]) e.control.push_back(read_point(c, ew + ": 'control'"));
        }
      }
      p.edges.push_back(std::move(e));
    }
    if (jp.contains("placement")) {
      const json& jl = jp["placement"];
      only_keys(jl, {"translation", "rotation"}, pn + ": 'placement'");
      if (jl.contains("translation")) p.placement.translation = read_vec3(jl["translation"], pn + ": 'translation'");
      if (jl.contains("rotation")) p.placement.rotation_deg = read_vec3(jl["rotation"], pn + ": 'rotation'");
    }
    if (panel_index.count(p.name)) throw InvalidInputError(where(fmt::format("panel name '{}' is used twice", p.name)));
    panel_index[p.name] = int(pat.panels.size());
    pat.panels.push_back(std::move(p));
  }
  if (j.contains("stitches")) {
    if (!j["stitches"].is_array()) throw InvalidInputError(where("'stitches' must be an array"));
    for (std::size_t si = 0; si < j["stitches"].size(); ++si) {
      const json& js = j["stitches"][si];
      const std::string sw = where(fmt::format("stitch #{}", si));
      only_keys(js, {"a", "b", "orientation"}, sw);
      Stitch st;
      for (const char* side : {"a", "b"}) {
        if (!js.contains(side)) throw InvalidInputError(fmt::format("{}: '{}' is missing", sw, side));
        const json& r = js[side];
        only_keys(r, {"panel", "edge"}, fmt::format("{} '{}'", sw, side));
        const std::string pn = read_string(r, "panel", sw), en = read_string(r, "edge", sw);
        const auto it = panel_index.find(pn);
        if (it == panel_index.end()) throw InvalidInputError(fmt::format("{}: no panel '{}'", sw, pn));
        const Panel& p = pat.panels[it->second];
        int e = -1;
        for (int k = 0; k < int(p.edges.size()); ++k)
          if (p.edges[k].label == en) e = k;
        if (e < 0) throw InvalidInputError(fmt::format("{}: panel '{}' has no edge '{}'", sw, pn, en));
        (side[0] == 'a' ? st.a : st.b) = EdgeRef{it->second, e};
      }
      const std::string o = js.contains("orientation") && js["orientation"].is_string()
                                ? js["orientation"].get<std::string>() : std::string("opposite");
      if (o != "opposite" && o != "same")
        throw InvalidInputError(fmt::format("{}: orientation must be \"opposite\" or \"same\"", sw));
      st.same_direction = o == "same";
      pat.stitches.push_back(st);
    }
  }
  validate_pattern(pat, source);
  return pat;
}

Pattern read_pattern(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open the pattern file");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InvalidInputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  return parse_pattern(j, path);
}

json pattern_to_json(const Pattern& pat) {
  json j;
  j["name"] = pat.name;
  j["units"] = "cm";
  j["panels"] = json::array();
  for (const Panel& p : pat.panels) {
    json jp;
    jp["name"] = p.name;
    jp["edges"] = json::array();
    for (const PanelEdge& e : p.edges) {
      json je;
      je["label"] = e.label;
      je["type"] = type_name(e.type);
      je["start"] = {e.start.x(), e.start.y()};
      if (e.type == EdgeType::kArc) {
        je["through"] = {e.control[0].x(), e.control[0].y()};
      } else if (!e.control.empty()) {
        je["control"] = json::array();
        for (const P2& c : e.control) je["control"].push_back({c.x(), c.y()});
      }
      jp["edges"].push_back(je);
    }
    const auto& t = p.placement.translation;
    const auto& r = p.placement.rotation_deg;
    jp["placement"] = {{"translation", {t.x(), t.y(), t.z()}}, {"rotation", {r.x(), r.y(), r.z()}}};
    j["panels"].push_back(jp);
  }
  j["stitches"] = json::array();
  for (const Stitch& s : pat.stitches) {
    j["stitches"].push_back(
        {{"a", {{"panel", pat.panels[s.a.panel].name}, {"edge", pat.panels[s.a.panel].edges[s.a.edge].label}}},
         {"b", {{"panel", pat.panels[s.b.panel].name}, {"edge", pat.panels[s.b.panel].edges[s.b.edge].label}}},
         {"orientation", s.same_direction ? "same" : "opposite"}});
  }
  return j;
}

std::string pattern_to_svg(const Pattern& pat) {
  std::set<std::pair<int, int>> stitched;
  for (const Stitch& s : pat.stitches) stitched.insert({s.a.panel, s.a.edge}), stitched.insert({s.b.panel, s.b.edge});
  const double gap = 6;
  double x0 = gap, height = 0;
  std::string body;
  for (int pi = 0; pi < int(pat.panels.size()); ++pi) {
    const Panel& p = pat.panels[pi];
    Eigen::AlignedBox2d box;
    for (int e = 0; e < int(p.edges.size()); ++e)
      for (const P2& q : edge_polyline(p, e, 32)) box.extend(q);
    height = std::max(height, box.sizes().y() + 2 * gap + 6);
    const double ox = x0 - box.min().x(), oy = gap + 6 + box.max().y();  // y flipped
    body += fmt::format("<g id=\"{}\"><text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"4\">{}</text>\n", p.name,
                        x0, gap + 3, p.name);
    for (int e = 0; e < int(p.edges.size()); ++e) {
      std::string d;
      const auto pl = edge_polyline(p, e, 48);
      for (std::size_t i = 0; i < pl.size(); ++i)
        d += fmt::format("{}{:.2f},{:.2f} ", i ? "L" : "M", ox + pl[i].x(), oy - pl[i].y());
      const bool st = stitched.count({pi, e}) > 0;
      body += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"0.4\"{}/>\n", d,
                          st ? "#1f5fbf" : "#c0392b", st ? "" : " stroke-dasharray=\"1.5,1\"");
      const P2 m = edge_point(p, e, 0.5);
      body += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"2.5\" fill=\"#333\">{}</text>\n",
                          ox + m.x(), oy - m.y(), p.edges[e].label);
    }
    body += "</g>\n";
    x0 += box.sizes().x() + gap;
  }
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"{0:.1f}cm\" height=\"{1:.1f}cm\" viewBox=\"0 0 {0:.1f} {1:.1f}\">\n"
      "<title>{2} (cm; blue: stitched, red dashed: open)</title>\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{3}</svg>\n",
      x0, height, pat.name, body);
}

}  // namespace gg::templates
