#include "gg/templates/garment_library.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::templates {
namespace {

using P2 = Eigen::Vector2d;

P2 mir(const P2& p) { return P2(-p.x(), p.y()); }

PanelEdge edge(std::string label, EdgeType type, P2 start, std::vector<P2> control = {}) {
  return PanelEdge{std::move(label), type, start, std::move(control)};
}

// A panel symmetric about x = 0: `bottom` (optional, from mir(right[0].start) to right[0].start),
// the right-hand chain, `top` (from its start to its mirror), then the chain mirrored. Right
// edges get the prefix "right_", their mirrors "left_".
Panel symmetric_panel(const std::string& name, const PanelEdge* bottom, const std::vector<PanelEdge>& right,
                      const PanelEdge& top) {
  Panel p;
  p.name = name;
  if (bottom) p.edges.push_back(*bottom);
  for (const PanelEdge& e : right) p.edges.push_back(edge("right_" + e.label, e.type, e.start, e.control));
  p.edges.push_back(top);
  for (int i = static_cast<int>(right.size()) - 1; i >= 0; --i) {
    const P2 end = i + 1 < static_cast<int>(right.size()) ? right[i + 1].start : top.start;
    std::vector<P2> c;
    for (auto it = right[i].control.rbegin(); it != right[i].control.rend(); ++it) c.push_back(mir(*it));
    p.edges.push_back(edge("left_" + right[i].label, right[i].type, mir(end), c));
  }
  return p;
}

// The panel mirrored in x (seen from the other side) with its outline still counter-clockwise:
// a back panel made from a front-view outline, placed facing -Z.
Panel mirrored_panel(const Panel& in, const std::string& name) {
  Panel p;
  p.name = name;
  const int n = static_cast<int>(in.edges.size());
  for (int i = n - 1; i >= 0; --i) {
    const P2 end = in.edges[(i + 1) % n].start;
    std::vector<P2> c;
    for (auto it = in.edges[i].control.rbegin(); it != in.edges[i].control.rend(); ++it) c.push_back(mir(*it));
    p.edges.push_back(edge(in.edges[i].label, in.edges[i].type, mir(end), c));
  }
  p.placement.rotation_deg = Eigen::Vector3d(0, 180, 0);
  return p;
}

int panel_index(const Pattern& pat, const std::string& name) {
  for (int i = 0; i < static_cast<int>(pat.panels.size()); ++i)
    if (pat.panels[i].name == name) return i;
  throw std::logic_error("garment library: no panel " + name);
}

void stitch(Pattern& pat, const std::string& pa, const std::string& ea, const std::string& pb,
            const std::string& eb) {
  Stitch s;
  s.a.panel = panel_index(pat, pa);
  s.b.panel = panel_index(pat, pb);
  for (int k = 0; k < static_cast<int>(pat.panels[s.a.panel].edges.size()); ++k)
    if (pat.panels[s.a.panel].edges[k].label == ea) s.a.edge = k;
  for (int k = 0; k < static_cast<int>(pat.panels[s.b.panel].edges.size()); ++k)
    if (pat.panels[s.b.panel].edges[k].label == eb) s.b.edge = k;
  if (s.a.edge < 0 || s.b.edge < 0) throw std::logic_error("garment library: no edge " + ea + "/" + eb);
  pat.stitches.push_back(s);
}

// Both sides of each named seam, front to back.
void stitch_sides(Pattern& pat, const std::string& front, const std::string& back,
                  const std::vector<std::string>& seams) {
  for (const std::string& s : seams)
    for (const char* side : {"right_", "left_"}) stitch(pat, front, side + s, back, side + s);
}

PanelEdge neck_edge(double nw, double H, double depth) {
  // A cubic whose middle is exactly `depth` below the ends.
  return edge("neck", EdgeType::kCubic, P2(nw, H), {P2(nw, H - 4.0 / 3 * depth), P2(-nw, H - 4.0 / 3 * depth)});
}

struct Top {
  double chest = 100, length = 70, shoulder = 44, armhole = 24, sleeve_length = 20, sleeve_opening = 32,
         sleeve_angle = 25, neck_width = 18, neck_depth = 9, back_neck_depth = 2.5, hem = 0, strap = 0;
  bool sleeves = true;
};

// Right-hand chain of a top from the hem corner to the neck point (nw, H).
std::vector<PanelEdge> top_chain(const Top& t) {
  const double w = t.chest / 4 + 1.5, xh = (t.hem > 0 ? t.hem : t.chest) / 4 + 1.5, H = t.length;
  const double Ay = H - t.armhole, nw = t.neck_width / 2;
  std::vector<PanelEdge> r;
  if (!t.sleeves) {
    const double so = nw + t.strap;
    r.push_back(edge("side", EdgeType::kLine, P2(xh, 0)));
    r.push_back(edge("armhole", EdgeType::kQuadratic, P2(w, Ay), {P2(so, Ay)}));
    r.push_back(edge("strap", EdgeType::kLine, P2(so, H)));
    return r;
  }
  const double a = t.sleeve_angle * std::numbers::pi / 180, rr = std::min(4.0, 0.2 * t.armhole);
  const P2 S(t.shoulder / 2, H - 4), A(w, Ay), d(std::cos(a), -std::sin(a)), nd(-std::sin(a), -std::cos(a));
  const P2 cuff_top = S + t.sleeve_length * d;
  const P2 q = A - S;
  const double width = std::abs(q.x() * d.y() - q.y() * d.x());
  const P2 cuff_bottom = cuff_top + std::min(t.sleeve_opening / 2, 0.9 * width) * nd;
  r.push_back(edge("side", EdgeType::kLine, P2(xh, 0)));
  r.push_back(edge("underarm", EdgeType::kCubic, P2(w, Ay - rr), {A, A}));
  r.push_back(edge("cuff", EdgeType::kLine, cuff_bottom));
  r.push_back(edge("sleeve_top", EdgeType::kLine, cuff_top));
  r.push_back(edge("shoulder", EdgeType::kLine, S));
  return r;
}

std::vector<std::string> top_seams(const Top& t) {
  if (!t.sleeves) return {"side", "strap"};
  return {"side", "underarm", "sleeve_top", "shoulder"};
}

Pattern make_top(const std::string& name, const Top& t, double collar = 0) {
  Pattern pat;
  pat.name = name;
  const double w = (t.hem > 0 ? t.hem : t.chest) / 4 + 1.5, nw = t.neck_width / 2, H = t.length;
  const PanelEdge hem = edge("hem", EdgeType::kLine, P2(-w, 0));
  const auto chain = top_chain(t);
  pat.panels.push_back(symmetric_panel("front", &hem, chain, neck_edge(nw, H, t.neck_depth)));
  pat.panels.push_back(mirrored_panel(symmetric_panel("back", &hem, chain, neck_edge(nw, H, t.back_neck_depth)), "back"));
  stitch_sides(pat, "front", "back", top_seams(t));
  if (collar > 0) {
    // A band collar: each half follows its neckline and stands `collar` above it.
    auto band = [&](const std::string& pname, double depth) {
      const double k = 4.0 / 3 * depth;
      Panel p;
      p.name = pname;
      p.edges.push_back(edge("neck", EdgeType::kCubic, P2(-nw, H), {P2(-nw, H - k), P2(nw, H - k)}));
      p.edges.push_back(edge("right_end", EdgeType::kLine, P2(nw, H)));
      p.edges.push_back(edge("top", EdgeType::kCubic, P2(nw, H + collar), {P2(nw, H + collar - k), P2(-nw, H + collar - k)}));
      p.edges.push_back(edge("left_end", EdgeType::kLine, P2(-nw, H + collar)));
      return p;
    };
    pat.panels.push_back(band("collar_front", t.neck_depth));
    pat.panels.push_back(mirrored_panel(band("collar_back", t.back_neck_depth), "collar_back"));
    stitch(pat, "front", "neck", "collar_front", "neck");
    stitch(pat, "back", "neck", "collar_back", "neck");
    stitch(pat, "collar_front", "right_end", "collar_back", "right_end");
    stitch(pat, "collar_front", "left_end", "collar_back", "left_end");
  }
  return pat;
}

Top top_from(const ParameterValues& v, Top t) {
  auto get = [&](const char* k, double& x) {
    if (auto it = v.find(k); it != v.end()) x = it->second;
  };
  get("chest", t.chest);
  get("length", t.length);
  get("shoulder", t.shoulder);
  get("armhole", t.armhole);
  get("sleeve_length", t.sleeve_length);
  get("sleeve_opening", t.sleeve_opening);
  get("sleeve_angle", t.sleeve_angle);
  get("neck_width", t.neck_width);
  get("neck_depth", t.neck_depth);
  get("hem", t.hem);
  get("strap", t.strap);
  return t;
}

Pattern make_tshirt(const ParameterValues& v) { return make_top("t-shirt", top_from(v, {})); }
Pattern make_long_sleeve(const ParameterValues& v) { return make_top("long-sleeve-shirt", top_from(v, {})); }
Pattern make_polo(const ParameterValues& v) { return make_top("polo-shirt", top_from(v, {}), v.at("collar_height")); }
Pattern make_tshirt_dress(const ParameterValues& v) { return make_top("t-shirt-dress", top_from(v, {})); }
Pattern make_tank(const ParameterValues& v) {
  Top t;
  t.sleeves = false;
  t.back_neck_depth = 6;
  return make_top("tank", top_from(v, t));
}
Pattern make_slip_dress(const ParameterValues& v) {
  Top t;
  t.sleeves = false;
  t.back_neck_depth = 8;
  return make_top("sleeveless-dress", top_from(v, t));
}

// A top's body: the torso sized to its chest (less the ease) and shoulders, anchored below the
// neck points, its arms along the sleeves (the sleeve's centre line from inside the armhole to
// just short of the cuff, 80% of the sleeve tube's radius, at most an adult's arm).
BodyProxy top_proxy(const Top& t) {
  BodyProxy b;
  const double chest = std::clamp(t.chest / 100 - 0.06, 0.70, 1.40);
  b.shape.chest_girth = chest;
  b.shape.waist_girth = std::clamp(chest * 0.80 / 0.96, 0.55, 1.40);
  double hip = chest * 0.98 / 0.96;
  if (t.hem > 0) hip = std::min(hip, t.hem / 100 - 0.06);
  b.shape.hip_girth = std::clamp(hip, 0.75, 1.45);
  b.shape.shoulder_width = std::clamp(t.sleeves ? t.shoulder / 100 - 0.07 : 0.38 * chest / 0.96, 0.28, 0.52);
  const double H = t.length;
  b.anchor = BodyProxy::Anchor::kNeck;
  b.anchor_y = H - 7.5;
  b.top_y = H - 5.5;
  if (!t.sleeves) return b;
  const double a = t.sleeve_angle * std::numbers::pi / 180;
  const P2 S(t.shoulder / 2, H - 4), A(t.chest / 4 + 1.5, H - t.armhole), d(std::cos(a), -std::sin(a)),
      nd(-std::sin(a), -std::cos(a));
  const P2 q = A - S;
  const double width = std::abs(q.x() * d.y() - q.y() * d.x());
  const double cw = std::min(t.sleeve_opening / 2, 0.9 * width);
  const P2 root = S + 0.5 * width * nd - 4.0 * d, end = S + t.sleeve_length * d + 0.5 * cw * nd - 1.5 * d;
  const double ra = std::min(4.7, 0.7 * width / std::numbers::pi), rb = std::min(4.0, 0.7 * cw / std::numbers::pi);
  for (const double sx : {1.0, -1.0})
    b.limbs.push_back({Eigen::Vector3d(sx * root.x(), root.y(), 0), Eigen::Vector3d(sx * end.x(), end.y(), 0), ra, rb});
  return b;
}

BodyProxy proxy_of_top(const ParameterValues& v) { return top_proxy(top_from(v, {})); }
BodyProxy proxy_of_sleeveless(const ParameterValues& v) {
  Top t;
  t.sleeves = false;
  return top_proxy(top_from(v, t));
}

Pattern make_jacket(const ParameterValues& v) {
  Top t = top_from(v, {});
  Pattern pat;
  pat.name = "open-jacket";
  const double w = t.chest / 4 + 1.5, nw = t.neck_width / 2, H = t.length, g = 1.0;
  const double ld = v.at("lapel_depth");
  const PanelEdge hem = edge("hem", EdgeType::kLine, P2(-w, 0));
  const auto chain = top_chain(t);
  Panel right;
  right.name = "right_front";
  right.edges.push_back(edge("hem", EdgeType::kLine, P2(g, 0)));
  for (const PanelEdge& e : chain) right.edges.push_back(edge("right_" + e.label, e.type, e.start, e.control));
  right.edges.push_back(edge("lapel", EdgeType::kLine, P2(nw, H)));
  right.edges.push_back(edge("centre_front", EdgeType::kLine, P2(g, H - ld)));
  Panel left = mirrored_panel(right, "left_front");
  left.placement.rotation_deg.setZero();
  for (PanelEdge& e : left.edges)
    if (e.label.rfind("right_", 0) == 0) e.label = "left_" + e.label.substr(6);
  pat.panels.push_back(right);
  pat.panels.push_back(left);
  pat.panels.push_back(mirrored_panel(symmetric_panel("back", &hem, chain, neck_edge(nw, H, t.back_neck_depth)), "back"));
  for (const std::string& s : top_seams(t)) {
    stitch(pat, "right_front", "right_" + s, "back", "right_" + s);
    stitch(pat, "left_front", "left_" + s, "back", "left_" + s);
  }
  return pat;
}

Pattern make_skirt(const std::string& name, const ParameterValues& v, bool aline) {
  const double H = v.at("length"), xw = v.at("waist") / 4 + 1.5;
  Pattern pat;
  pat.name = name;
  std::vector<PanelEdge> chain;
  PanelEdge hem;
  std::vector<std::string> seams;
  if (aline) {
    const double xh = v.at("hem") / 4;
    hem = edge("hem", EdgeType::kArc, P2(-xh, 0), {P2(0, -0.06 * xh)});
    chain.push_back(edge("side", EdgeType::kLine, P2(xh, 0)));
    seams = {"side"};
  } else {
    const double xhip = v.at("hip") / 4 + 1.5, hd = std::min(20.0, 0.4 * H);
    hem = edge("hem", EdgeType::kLine, P2(-(xhip - 1), 0));
    chain.push_back(edge("side", EdgeType::kLine, P2(xhip - 1, 0)));
    chain.push_back(edge("hip", EdgeType::kQuadratic, P2(xhip, H - hd), {P2(xhip, H - 0.4 * hd)}));
    seams = {"side", "hip"};
  }
  const PanelEdge waist = edge("waist", EdgeType::kLine, P2(xw, H));
  pat.panels.push_back(symmetric_panel("front", &hem, chain, waist));
  pat.panels.push_back(mirrored_panel(symmetric_panel("back", &hem, chain, waist), "back"));
  stitch_sides(pat, "front", "back", seams);
  return pat;
}

// A skirt's body: waist and hips (less the ease) anchored just below the waistband, the hip
// section continued down.
BodyProxy skirt_proxy(const ParameterValues& v, bool aline) {
  BodyProxy b;
  const double H = v.at("length"), waist = std::clamp(v.at("waist") / 100 - 0.04, 0.55, 1.40);
  double hip = 0;
  if (aline) {
    const double xw = v.at("waist") / 4 + 1.5, xh = v.at("hem") / 4, t = std::min(1.0, 18.0 / H);
    hip = std::min(1.22 * waist, 4 * (xw + (xh - xw) * t) / 100 - 0.06);
  } else {
    hip = v.at("hip") / 100 - 0.06;
  }
  b.shape.waist_girth = waist;
  b.shape.hip_girth = std::clamp(std::max(hip, waist), 0.75, 1.45);
  b.anchor = BodyProxy::Anchor::kWaist;
  b.anchor_y = H - 2;
  b.top_y = H + 2;
  return b;
}
BodyProxy proxy_of_straight_skirt(const ParameterValues& v) { return skirt_proxy(v, false); }
BodyProxy proxy_of_aline_skirt(const ParameterValues& v) { return skirt_proxy(v, true); }

Pattern make_straight_skirt(const ParameterValues& v) { return make_skirt("straight-skirt", v, false); }
Pattern make_aline_skirt(const ParameterValues& v) { return make_skirt("a-line-skirt", v, true); }

Pattern make_legwear(const std::string& name, const ParameterValues& v) {
  const double H = v.at("length"), cy = H - v.at("rise"), g = 4, g2 = 2.5;
  const double xw = v.at("waist") / 4 + 1.5, xhip = v.at("hip") / 4 + 2, xh = g + v.at("leg_opening") / 2;
  const double hd = std::min(18.0, 0.45 * H);
  Pattern pat;
  pat.name = name;
  const PanelEdge crotch = edge("crotch", EdgeType::kArc, P2(-g2, cy), {P2(0, cy + g2)});
  const std::vector<PanelEdge> chain = {edge("inseam", EdgeType::kLine, P2(g2, cy)),
                                        edge("hem", EdgeType::kLine, P2(g, 0)),
                                        edge("outseam", EdgeType::kLine, P2(xh, 0)),
                                        edge("hip", EdgeType::kQuadratic, P2(xhip, H - hd), {P2(xhip, H - 0.4 * hd)})};
  const PanelEdge waist = edge("waist", EdgeType::kLine, P2(xw, H));
  pat.panels.push_back(symmetric_panel("front", &crotch, chain, waist));
  pat.panels.push_back(mirrored_panel(symmetric_panel("back", &crotch, chain, waist), "back"));
  stitch(pat, "front", "crotch", "back", "crotch");
  stitch_sides(pat, "front", "back", {"inseam", "outseam", "hip"});
  return pat;
}

// Trousers' body: waist and hips, the torso cut where the crotch seam still reaches under it,
// and a leg along each trouser leg from the crotch to just above the hem (80% of the leg tube's
// radius, at most an adult's thigh and calf).
BodyProxy legwear_proxy(const ParameterValues& v) {
  BodyProxy b;
  const double H = v.at("length"), cy = H - v.at("rise"), g = 4, g2 = 2.5;
  const double xhip = v.at("hip") / 4 + 2, xh = g + v.at("leg_opening") / 2, hd = std::min(18.0, 0.45 * H);
  const double waist = std::clamp(v.at("waist") / 100 - 0.04, 0.55, 1.40);
  b.shape.waist_girth = waist;
  // Hips wider than the waist (up to the trousers' own hip less 2 cm), so the trousers rest on them.
  b.shape.hip_girth = std::clamp(std::min(std::max(waist + 0.1, v.at("hip") / 100 - 0.06), v.at("hip") / 100 + 0.06), 0.75, 1.45);
  b.anchor = BodyProxy::Anchor::kWaist;
  b.anchor_y = H - 2;
  b.cut_below = true;
  // The torso above the waistband too (to the lower ribs): cut just above it, the growing proxy
  // pushed the waistband up over the cut and the back of the garment through its front.
  b.top_y = H + 20;
  // The crotch seam runs from the front waist down, under the torso and up to the back waist, and
  // the pattern gives it 2 (rise - g2): the front and back centre lines. It must cover the torso's
  // depth plus twice the drop from the waist to the torso's cut (with 5% to spare), or the
  // growing torso lifts the crotch and pushes the cloth through itself (the shorts' back through
  // their front, trousers slipping down the hips to ~14 cm deep). So the torso ends where the
  // crotch seam still reaches under it, its depth measured on the proxy a centimetre above the
  // cut, and the legs below it; at most at the crotch's height + 4 cm.
  const double crotch_seam = 0.95 * 2 * (v.at("rise") - g2);
  b.bottom_y = cy + 4;
  for (int it = 0; it < 3; ++it) {
    const BodyProxyField field(b);
    double z0 = 1e9, z1 = -1e9;
    for (double z = -40; z <= 40; z += 0.5)
      if (field(Eigen::Vector3d(0, (b.bottom_y + 1) / 100, z / 100)) < 0) z0 = std::min(z0, z), z1 = std::max(z1, z);
    b.bottom_y = std::max(cy + 4, H - 0.5 * (crotch_seam - (z1 > z0 ? z1 - z0 : 0.0)));
  }
  const double xo = xh + (xhip - xh) * std::clamp(cy / (H - hd), 0.0, 1.0);  // outseam at the crotch
  // The hem's end of the leg at most a thigh's radius just below the crotch, a calf's at a
  // trouser's length below it.
  const double rb_max = 8.5 - 2.5 * std::clamp(cy / 70.0, 0.0, 1.0);
  const double ra = std::min(8.5, 0.8 * (xo - g2) / std::numbers::pi), rb = std::min(rb_max, 0.8 * (xh - g) / std::numbers::pi);
  for (const double sx : {1.0, -1.0})
    b.limbs.push_back({Eigen::Vector3d(sx * 0.5 * (g2 + xo), cy + 5, 0), Eigen::Vector3d(sx * 0.5 * (g + xh), 1.5, 0), ra, rb});
  return b;
}

Pattern make_pants(const ParameterValues& v) { return make_legwear("pants", v); }
Pattern make_shorts(const ParameterValues& v) { return make_legwear("shorts", v); }

Pattern make_poncho(const ParameterValues& v) {
  const double W = v.at("width") / 2, H = v.at("length"), nw = v.at("neck_width") / 2, drop = v.at("shoulder_drop");
  Pattern pat;
  pat.name = "poncho";
  const PanelEdge hem = edge("hem", EdgeType::kLine, P2(-W, 0));
  const std::vector<PanelEdge> chain = {edge("side", EdgeType::kLine, P2(W, 0)),
                                        edge("shoulder", EdgeType::kLine, P2(W, H - drop))};
  pat.panels.push_back(symmetric_panel("front", &hem, chain, neck_edge(nw, H, v.at("neck_depth"))));
  pat.panels.push_back(mirrored_panel(symmetric_panel("back", &hem, chain, neck_edge(nw, H, 3)), "back"));
  stitch_sides(pat, "front", "back", {"shoulder"});
  return pat;
}

// A poncho's body: shoulders and torso of the default adult below the neck opening.
BodyProxy poncho_proxy(const ParameterValues& v) {
  BodyProxy b;
  b.anchor = BodyProxy::Anchor::kNeck;
  b.anchor_y = v.at("length") - 6;
  b.top_y = v.at("length") - 4;
  return b;
}

using GP = GarmentParameter;
const GP kChest{"chest", 100, 84, 130, "chest circumference (ease is added)"};
const GP kShoulder{"shoulder", 44, 38, 50, "shoulder width, point to point"};
const GP kArmhole{"armhole", 24, 20, 28, "armhole depth below the neck point"};
const GP kNeckWidth{"neck_width", 18, 14, 22, "neck opening width"};

std::vector<GarmentKind> build_library() {
  const RestShapeOptions top_rest{1.8, 5.5, 15}, skirt_rest{2.0, 6.0, 15}, leg_rest{1.6, 4.0, 12}, poncho_rest{2.0, 6.0, 20};
  std::vector<GarmentKind> lib;
  lib.push_back({"t-shirt", "top", "short-sleeve T-shirt, kimono sleeves", 4,
                 {kChest, {"length", 70, 55, 85, "neck point to hem"}, kShoulder, kArmhole,
                  {"sleeve_length", 20, 10, 32, "along the sleeve top from the shoulder point"},
                  {"sleeve_opening", 32, 26, 38, "cuff circumference"},
                  {"sleeve_angle", 25, 15, 40, "sleeve below horizontal (degrees)"}, kNeckWidth,
                  {"neck_depth", 9, 5, 14, "front neck depth"}},
                 top_rest, make_tshirt, proxy_of_top});
  lib.push_back({"long-sleeve-shirt", "top", "long-sleeve shirt", 4,
                 {kChest, {"length", 72, 55, 85, "neck point to hem"}, kShoulder, kArmhole,
                  {"sleeve_length", 60, 45, 64, "along the sleeve top from the shoulder point"},
                  {"sleeve_opening", 24, 20, 30, "cuff circumference"},
                  {"sleeve_angle", 40, 34, 44, "sleeve below horizontal (degrees)"}, kNeckWidth,
                  {"neck_depth", 8, 5, 14, "front neck depth"}},
                 top_rest, make_long_sleeve, proxy_of_top});
  lib.push_back({"tank", "top", "tank top (sleeveless, straps)", 4,
                 {{"chest", 96, 84, 124, "chest circumference (ease is added)"},
                  {"length", 66, 55, 80, "strap top to hem"}, {"armhole", 22, 18, 26, "armhole depth"},
                  {"strap", 6, 3, 8, "strap width"}, kNeckWidth, {"neck_depth", 12, 6, 18, "front neck depth"}},
                 top_rest, make_tank, proxy_of_sleeveless});
  lib.push_back({"polo-shirt", "top", "collared shirt (band collar), short sleeves", 4,
                 {kChest, {"length", 72, 55, 85, "neck point to hem"}, kShoulder, kArmhole,
                  {"sleeve_length", 22, 10, 32, "along the sleeve top from the shoulder point"},
                  {"sleeve_opening", 32, 26, 38, "cuff circumference"},
                  {"sleeve_angle", 25, 15, 40, "sleeve below horizontal (degrees)"}, kNeckWidth,
                  {"neck_depth", 7, 5, 12, "front neck depth"},
                  {"collar_height", 4.5, 4, 7, "height of the band collar"}},
                 top_rest, make_polo, proxy_of_top});
  lib.push_back({"t-shirt-dress", "dress", "short-sleeve dress, flared", 4,
                 {kChest, {"length", 95, 80, 115, "neck point to hem"}, kShoulder, kArmhole,
                  {"sleeve_length", 18, 10, 32, "along the sleeve top from the shoulder point"},
                  {"sleeve_opening", 32, 26, 38, "cuff circumference"},
                  {"sleeve_angle", 25, 15, 40, "sleeve below horizontal (degrees)"}, kNeckWidth,
                  {"neck_depth", 9, 5, 14, "front neck depth"}, {"hem", 130, 100, 170, "hem circumference"}},
                 top_rest, make_tshirt_dress, proxy_of_top});
  lib.push_back({"sleeveless-dress", "dress", "sleeveless (slip) dress with thin straps", 4,
                 {{"chest", 92, 84, 124, "chest circumference (ease is added)"},
                  {"length", 105, 85, 125, "strap top to hem"}, {"armhole", 21, 18, 26, "armhole depth"},
                  {"strap", 3, 2, 6, "strap width"}, kNeckWidth, {"neck_depth", 14, 6, 18, "front neck depth"},
                  {"hem", 130, 100, 180, "hem circumference"}},
                 top_rest, make_slip_dress, proxy_of_sleeveless});
  lib.push_back({"straight-skirt", "skirt", "straight (pencil) skirt", 2,
                 {{"waist", 72, 60, 100, "waist circumference"}, {"hip", 100, 84, 124, "hip circumference"},
                  {"length", 60, 40, 80, "waist to hem"}},
                 skirt_rest, make_straight_skirt, proxy_of_straight_skirt});
  lib.push_back({"a-line-skirt", "skirt", "A-line skirt", 2,
                 {{"waist", 72, 60, 100, "waist circumference"}, {"length", 60, 40, 90, "waist to hem"},
                  {"hem", 180, 130, 260, "hem circumference"}},
                 skirt_rest, make_aline_skirt, proxy_of_aline_skirt});
  lib.push_back({"pants", "trousers", "long trousers", 3,
                 {{"waist", 80, 64, 110, "waist circumference"}, {"hip", 100, 84, 124, "hip circumference"},
                  {"length", 102, 85, 115, "waist to hem"}, {"rise", 28, 22, 34, "waist to crotch"},
                  {"leg_opening", 40, 30, 56, "hem circumference of a leg"}},
                 leg_rest, make_pants, legwear_proxy});
  lib.push_back({"shorts", "trousers", "shorts", 3,
                 {{"waist", 80, 64, 110, "waist circumference"}, {"hip", 100, 84, 124, "hip circumference"},
                  {"length", 45, 35, 60, "waist to hem"}, {"rise", 27, 22, 30, "waist to crotch"},
                  {"leg_opening", 56, 44, 70, "hem circumference of a leg"}},
                 leg_rest, make_shorts, legwear_proxy});
  lib.push_back({"poncho", "poncho", "poncho (open sides)", 2,
                 {{"width", 120, 90, 150, "total width"}, {"length", 75, 55, 90, "shoulder to hem"},
                  {"neck_width", 26, 20, 32, "neck opening width"}, {"neck_depth", 10, 6, 14, "front neck depth"},
                  {"shoulder_drop", 10, 4, 16, "drop from neck to the panel's side"}},
                 poncho_rest, make_poncho, poncho_proxy});
  lib.push_back({"open-jacket", "jacket", "open-front jacket (cardigan), long sleeves", 3,
                 {{"chest", 104, 84, 130, "chest circumference (ease is added)"},
                  {"length", 68, 55, 85, "neck point to hem"}, {"shoulder", 46, 38, 50, "shoulder width"},
                  {"armhole", 25, 20, 28, "armhole depth below the neck point"},
                  {"sleeve_length", 60, 45, 64, "along the sleeve top from the shoulder point"},
                  {"sleeve_opening", 28, 22, 34, "cuff circumference"},
                  {"sleeve_angle", 40, 34, 44, "sleeve below horizontal (degrees)"}, kNeckWidth,
                  {"lapel_depth", 24, 10, 35, "depth of the V where the fronts part"}},
                 top_rest, make_jacket, proxy_of_top});
  return lib;
}

}  // namespace

const std::vector<GarmentKind>& garment_library() {
  static const std::vector<GarmentKind> lib = build_library();
  return lib;
}

const GarmentKind* find_garment(const std::string& name) {
  for (const GarmentKind& k : garment_library())
    if (k.name == name) return &k;
  return nullptr;
}

const GarmentParameter* find_parameter(const GarmentKind& kind, const std::string& name) {
  for (const GarmentParameter& p : kind.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

ParameterValues resolve_parameters(const GarmentKind& kind, const ParameterValues& values) {
  ParameterValues out;
  for (const GarmentParameter& p : kind.parameters) out[p.name] = p.value;
  for (const auto& [k, v] : values) {
    const GarmentParameter* it = find_parameter(kind, k);
    if (!it) {
      std::string list;
      for (const GarmentParameter& p : kind.parameters) list += (list.empty() ? "" : ", ") + p.name;
      throw UsageError(fmt::format("--param {}: {} has no parameter '{}' (parameters: {})", k, kind.name, k, list));
    }
    if (!(std::isfinite(v) && v >= it->min && v <= it->max))
      throw UsageError(fmt::format("--param {}: {} is outside the range [{}, {}] of {}", k, v, it->min, it->max, kind.name));
    out[k] = v;
  }
  return out;
}

Pattern make_pattern(const GarmentKind& kind, const ParameterValues& values) {
  return kind.make(resolve_parameters(kind, values));
}

SewnGarment make_garment(const GarmentKind& kind, const ParameterValues& values, double particle_distance_cm) {
  SewOptions o;
  o.mesh.particle_distance = particle_distance_cm;
  o.rest = kind.rest;
  const ParameterValues v = resolve_parameters(kind, values);
  if (kind.proxy) o.relax.body = kind.proxy(v);
  return sew_pattern(kind.make(v), o);
}

}  // namespace gg::templates
