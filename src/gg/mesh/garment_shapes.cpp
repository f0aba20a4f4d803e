#include "gg/mesh/garment_shapes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/mesh/delaunay_2d.h"
#include "gg/mesh/polyline.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/seam_rolloff.h"

namespace gg {
namespace {

using P2 = Eigen::Vector2d;

// One stretch of the outline: a dense polyline, and whether it is a seam (front and back are
// sewn together there) or an opening (left open).
struct Piece {
  std::vector<P2> pts;
  bool seam = false;
};

// How the two panels are rounded apart: a seam rolls over a quarter circle of radius `roll`
// (vertical tangent at the seam, so front and back meet smoothly), then the panel rises by up
// to `bulge` over the distance `spread`. The horizontal shortening the roll causes is given back
// over `3 * roll`, so the interior of a panel keeps its 2D shape.
struct Inflation {
  double roll = 0.018;
  double bulge = 0.05;
  double spread = 0.15;
};

struct PanelMesh {
  std::vector<P2> P;                    // 2D vertices
  std::vector<char> on_seam;            // per vertex
  std::vector<Eigen::Vector3i> tris;    // counter-clockwise
};

PanelMesh mesh_panel(const std::vector<Piece>& pieces, double h, int smoothing) {
  PanelMesh m;
  std::vector<P2> poly;  // the outline, as sampled
  for (const Piece& pc : pieces) {
    const std::vector<P2> s = resample_polyline(pc.pts, h);
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
      poly.push_back(s[i]);
      m.on_seam.push_back(pc.seam);
    }
  }
  // A vertex starting an opening but ending a seam is a seam vertex too.
  const int nb = static_cast<int>(poly.size());
  {
    std::vector<char> seam_edge(nb);  // edge i runs poly[i] -> poly[i+1]
    for (int i = 0; i < nb; ++i) seam_edge[i] = m.on_seam[i];
    for (int i = 0; i < nb; ++i) m.on_seam[i] = seam_edge[i] || seam_edge[(i + nb - 1) % nb];
  }
  // Interior points on a triangular lattice, kept away from the outline.
  Eigen::AlignedBox2d box;
  for (const P2& p : poly) box.extend(p);
  std::vector<P2> pts = poly;
  const double dy = h * std::sqrt(3.0) / 2;
  int row = 0;
  for (double y = box.min().y() + 0.5 * dy; y < box.max().y(); y += dy, ++row) {
    for (double x = box.min().x() + (row % 2 ? 0.5 * h : 0.0); x < box.max().x(); x += h) {
      const P2 p(x, y);
      if (!point_in_polygon(poly, p)) continue;
      double d = 1e30;
      for (int i = 0; i < nb; ++i) d = std::min(d, point_segment_distance(p, poly[i], poly[(i + 1) % nb]));
      if (d >= 0.65 * h) pts.push_back(p);
    }
  }
  m.on_seam.resize(pts.size(), 0);
  std::vector<Eigen::Vector3i> all = delaunay_triangulation(pts);
  for (const auto& t : all) {
    const P2 c = (pts[t[0]] + pts[t[1]] + pts[t[2]]) / 3.0;
    if (point_in_polygon(poly, c)) m.tris.push_back(t);
  }
  // Every outline segment must be an edge of exactly one kept triangle, and no interior edge may
  // join two seam vertices (front and back would then share it with four faces).
  std::map<std::pair<int, int>, int> edge_count;
  for (const auto& t : m.tris)
    for (int k = 0; k < 3; ++k) ++edge_count[std::minmax(t[k], t[(k + 1) % 3])];
  for (int i = 0; i < nb; ++i) {
    auto it = edge_count.find(std::minmax(i, (i + 1) % nb));
    if (it == edge_count.end() || it->second != 1)
      throw TopologyError(fmt::format("garment_shapes: outline edge {} not recovered (h = {})", i, h));
  }
  for (const auto& [e, n] : edge_count) {
    if (n == 2 && m.on_seam[e.first] && m.on_seam[e.second])
      throw TopologyError(fmt::format("garment_shapes: interior edge joins two seam vertices (h = {})", h));
  }
  // Laplacian relaxation of interior vertices; undone if it would flip a triangle.
  std::vector<std::vector<int>> nbr(pts.size());
  for (const auto& t : m.tris)
    for (int k = 0; k < 3; ++k) nbr[t[k]].push_back(t[(k + 1) % 3]);
  for (int it = 0; it < smoothing; ++it) {
    std::vector<P2> next = pts;
    for (std::size_t v = nb; v < pts.size(); ++v) {
      if (nbr[v].empty()) continue;
      P2 s = P2::Zero();
      for (int u : nbr[v]) s += pts[u];
      next[v] = s / double(nbr[v].size());
    }
    bool ok = true;
    for (const auto& t : m.tris) ok = ok && orient2d(next[t[0]], next[t[1]], next[t[2]]) > 0;
    if (!ok) break;
    pts = std::move(next);
  }
  // Drop lattice points no triangle uses (none expected) by compacting.
  std::vector<int> remap(pts.size(), -1);
  int n = 0;
  for (const auto& t : m.tris)
    for (int k = 0; k < 3; ++k)
      if (remap[t[k]] < 0) remap[t[k]] = -2;
  for (std::size_t v = 0; v < pts.size(); ++v)
    if (remap[v] == -2 || static_cast<int>(v) < nb) remap[v] = n++;
  m.P.resize(n);
  std::vector<char> seam(n);
  for (std::size_t v = 0; v < pts.size(); ++v) {
    if (remap[v] < 0) continue;
    m.P[remap[v]] = pts[v];
    seam[remap[v]] = m.on_seam[v];
  }
  m.on_seam = std::move(seam);
  for (auto& t : m.tris)
    for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
  return m;
}

TriMesh build_garment(const std::vector<Piece>& pieces, const GarmentShapeOptions& opt,
                      const Inflation& inf) {
  const double h = opt.edge_length;
  if (!(h >= 0.002 && h <= 0.1)) {
    throw InvalidInputError(
        fmt::format("garment_shapes: edge_length {} is outside [0.002, 0.1] m", h));
  }
  const PanelMesh pm = mesh_panel(pieces, h, opt.smoothing_iterations);
  const int n = static_cast<int>(pm.P.size());
  // 3D position of each panel vertex from its distance to the nearest seam.
  std::vector<std::pair<P2, P2>> seams;
  for (const Piece& pc : pieces)
    if (pc.seam)
      for (std::size_t i = 0; i + 1 < pc.pts.size(); ++i) seams.emplace_back(pc.pts[i], pc.pts[i + 1]);
  MatX3d front(n, 3);
  for (int v = 0; v < n; ++v) {
    const P2 p = pm.P[v];
    double d = 1e30;
    P2 q = p;
    for (const auto& [a, b] : seams) {
      P2 cq;
      const double dd = point_segment_distance(p, a, b, &cq);
      if (dd < d) d = dd, q = cq;
    }
    if (pm.on_seam[v]) d = 0, q = p;
    const P2 u = d > 0 ? P2((p - q) / d) : P2::Zero();
    const SeamOffset off = seam_offset(d, {inf.roll, inf.bulge, inf.spread}, h);
    const P2 xy = q + u * off.along;
    front.row(v) << xy.x(), xy.y(), off.out;
  }
  // Back panel: the same triangles mirrored in z and reversed; seam vertices are shared.
  std::vector<int> back_index(n);
  int nv = n;
  for (int v = 0; v < n; ++v) back_index[v] = pm.on_seam[v] ? v : nv++;
  TriMesh m;
  m.V.resize(nv, 3);
  m.V.topRows(n) = front;
  for (int v = 0; v < n; ++v)
    if (!pm.on_seam[v]) m.V.row(back_index[v]) << front(v, 0), front(v, 1), -front(v, 2);
  const int nt = static_cast<int>(pm.tris.size());
  m.F.resize(2 * nt, 3);
  m.FUV.resize(2 * nt, 3);
  m.face_group.resize(2 * nt);
  for (int t = 0; t < nt; ++t) {
    const auto& tr = pm.tris[t];
    m.F.row(t) << tr[0], tr[1], tr[2];
    m.FUV.row(t) << tr[0], tr[1], tr[2];
    m.F.row(nt + t) << back_index[tr[0]], back_index[tr[2]], back_index[tr[1]];
    m.FUV.row(nt + t) << n + tr[0], n + tr[2], n + tr[1];
    m.face_group(t) = 0;
    m.face_group(nt + t) = 1;
  }
  m.group_names = {"front", "back"};
  // UVs: the panel layout, front on the left half, back mirrored on the right half.
  Eigen::AlignedBox2d box;
  for (const P2& p : pm.P) box.extend(p);
  const double s = std::min(0.46 / box.sizes().x(), 0.92 / box.sizes().y());
  m.UV.resize(2 * n, 2);
  for (int v = 0; v < n; ++v) {
    const P2 p = pm.P[v];
    m.UV.row(v) << 0.02 + (p.x() - box.min().x()) * s, 0.04 + (p.y() - box.min().y()) * s;
    m.UV.row(n + v) << 0.52 + (box.max().x() - p.x()) * s, 0.04 + (p.y() - box.min().y()) * s;
  }
  return m;
}

std::vector<P2> mirrored(const std::vector<P2>& p) {
  std::vector<P2> out;
  for (auto it = p.rbegin(); it != p.rend(); ++it) out.emplace_back(-it->x(), it->y());
  return out;
}

}  // namespace

TriMesh make_tshirt_mesh(const GarmentShapeOptions& o) {
  // Right half of the outline, counter-clockwise, from the hem's centre line to the neck's.
  const P2 d(std::cos(std::numbers::pi / 6), -std::sin(std::numbers::pi / 6));  // sleeve axis
  const P2 armpit(0.26, 0.44), shoulder(0.23, 0.66);
  const P2 cuff_top = shoulder + 0.25 * d, cuff_bottom = armpit + 0.13 * d;
  const P2 cuff_dir = (cuff_top - cuff_bottom).normalized();
  const P2 cuff_b = cuff_top - cuff_dir * 0.19;  // a 0.19 m wide cuff
  const std::vector<P2> side = round_corners({P2(0.26, 0), armpit, cuff_b}, 0.04);
  std::vector<Piece> pieces;
  pieces.push_back({{P2(-0.26, 0), P2(0.26, 0)}, false});                 // hem
  pieces.push_back({side, true});                                         // side + underarm
  pieces.push_back({{cuff_b, cuff_top}, false});                          // right cuff
  pieces.push_back({{cuff_top, shoulder, P2(0.085, 0.70)}, true});        // sleeve top + shoulder
  pieces.push_back({ellipse_arc(P2(0, 0.70), 0.085, 0.09, 0.0, -std::numbers::pi), false});  // neck
  pieces.push_back({mirrored({cuff_top, shoulder, P2(0.085, 0.70)}), true});
  pieces.push_back({mirrored({cuff_b, cuff_top}), false});
  pieces.push_back({mirrored(side), true});
  // arc_points runs the neck from +x to -x through the dip, as the outline needs.
  return build_garment(pieces, o, Inflation{0.018, 0.055, 0.15});
}

TriMesh make_tshirt_dress_mesh(const GarmentShapeOptions& o) {
  // The T-shirt's short sleeves on a fitted bodice that flares from the waist into an A-line
  // skirt; right half of the outline from the hem's centre line to the neck's, as the T-shirt.
  const P2 d(std::cos(std::numbers::pi / 6), -std::sin(std::numbers::pi / 6));  // sleeve axis
  const P2 armpit(0.245, 0.83), shoulder(0.215, 1.02);
  const P2 cuff_top = shoulder + 0.22 * d, cuff_bottom = armpit + 0.11 * d;
  const P2 cuff_dir = (cuff_top - cuff_bottom).normalized();
  const P2 cuff_b = cuff_top - cuff_dir * 0.17;  // a 0.17 m wide cuff
  const std::vector<P2> side =
      round_corners({P2(0.42, 0), P2(0.225, 0.64), armpit, cuff_b}, 0.04);
  std::vector<Piece> pieces;
  pieces.push_back({{P2(-0.42, 0), P2(0.42, 0)}, false});                 // hem
  pieces.push_back({side, true});                                         // side + underarm
  pieces.push_back({{cuff_b, cuff_top}, false});                          // right cuff
  pieces.push_back({{cuff_top, shoulder, P2(0.08, 1.05)}, true});         // sleeve top + shoulder
  pieces.push_back({ellipse_arc(P2(0, 1.05), 0.08, 0.10, 0.0, -std::numbers::pi), false});  // neck
  pieces.push_back({mirrored({cuff_top, shoulder, P2(0.08, 1.05)}), true});
  pieces.push_back({mirrored({cuff_b, cuff_top}), false});
  pieces.push_back({mirrored(side), true});
  // Rounder than the flat panels of the T-shirt: about 0.25 m deep, as a dress worn on a body.
  return build_garment(pieces, o, Inflation{0.018, 0.105, 0.15});
}

TriMesh make_trousers_mesh(const GarmentShapeOptions& o) {
  std::vector<Piece> pieces;
  const std::vector<P2> outer = {P2(0.23, 0), P2(0.22, 0.80), P2(0.19, 1.0)};
  pieces.push_back({{P2(-0.23, 0), P2(-0.05, 0)}, false});                                 // left leg
  pieces.push_back({round_corners({P2(-0.05, 0), P2(0, 0.70), P2(0.05, 0)}, 0.03), true});      // inseams
  pieces.push_back({{P2(0.05, 0), P2(0.23, 0)}, false});                                   // right leg
  pieces.push_back({outer, true});
  pieces.push_back({{P2(0.19, 1.0), P2(-0.19, 1.0)}, false});                              // waist
  pieces.push_back({mirrored(outer), true});
  return build_garment(pieces, o, Inflation{0.016, 0.04, 0.12});
}

TriMesh make_skirt_mesh(const GarmentShapeOptions& o) {
  std::vector<Piece> pieces;
  pieces.push_back({{P2(-0.32, 0), P2(0.32, 0)}, false});   // hem
  pieces.push_back({{P2(0.32, 0), P2(0.18, 0.6)}, true});   // right side seam
  pieces.push_back({{P2(0.18, 0.6), P2(-0.18, 0.6)}, false});  // waist
  pieces.push_back({{P2(-0.18, 0.6), P2(-0.32, 0)}, true});
  return build_garment(pieces, o, Inflation{0.02, 0.06, 0.15});
}

namespace {

// A sleeveless top (tank top, dress bodice): outline from the hem corner up the right side to
// the armpit, armhole, strap, and the neck, mirrored for the left side.
std::vector<Piece> sleeveless(const std::vector<P2>& right_side, P2 armpit, P2 strap_out,
                              P2 strap_in, double neck_depth) {
  std::vector<Piece> pieces;
  const P2 hem_r = right_side.front();
  pieces.push_back({{P2(-hem_r.x(), hem_r.y()), hem_r}, false});  // hem
  pieces.push_back({right_side, true});
  // Armhole: a quarter ellipse from the armpit, curving in and up to the strap.
  std::vector<P2> arm;
  const P2 c(strap_out.x() + 0.0, armpit.y());
  const double rx = armpit.x() - strap_out.x(), ry = strap_out.y() - armpit.y();
  for (int k = 0; k <= 32; ++k) {
    const double t = 0.5 * std::numbers::pi * k / 32;
    arm.push_back(c + P2(rx * std::cos(t), ry * std::sin(t)));
  }
  pieces.push_back({arm, false});
  pieces.push_back({{strap_out, strap_in}, true});
  pieces.push_back({ellipse_arc(P2(0, strap_in.y()), strap_in.x(), neck_depth, 0.0,
                               -std::numbers::pi), false});
  pieces.push_back({mirrored({strap_out, strap_in}), true});
  pieces.push_back({mirrored(arm), false});
  pieces.push_back({mirrored(right_side), true});
  return pieces;
}

}  // namespace

TriMesh make_dress_mesh(const GarmentShapeOptions& o) {
  const P2 armpit(0.21, 0.95);
  return build_garment(sleeveless({P2(0.40, 0), P2(0.18, 0.70), armpit}, armpit, P2(0.13, 1.2),
                                  P2(0.075, 1.2), 0.12),
                       o, Inflation{0.018, 0.05, 0.15});
}

TriMesh make_tank_top_mesh(const GarmentShapeOptions& o) {
  const P2 armpit(0.25, 0.42);
  return build_garment(sleeveless({P2(0.25, 0), armpit}, armpit, P2(0.13, 0.66), P2(0.075, 0.66),
                                  0.13),
                       o, Inflation{0.018, 0.05, 0.15});
}

// A coarse watertight guide of a sleeveless A-line dress (metres, Y up): the kind of mesh an
// image-to-3D tool produces, openings closed.
TriMesh make_dress_guide_mesh() {
  return make_loft({{0.00, 0.40, 0.28},
                    {0.25, 0.36, 0.25},
                    {0.50, 0.28, 0.19},
                    {0.72, 0.23, 0.155},
                    {0.95, 0.26, 0.165},
                    {1.12, 0.23, 0.13},
                    {1.20, 0.10, 0.07}},
                   48, 6);
}

// A coarse watertight guide of a long, flared tunic with short sleeves: a coarse procedural
// T-shirt stretched below the chest and flared toward the hem, each opening closed by a fan (the
// caps an image-to-3D tool puts over neck, sleeves and hem).
TriMesh make_tunic_guide_mesh() {
  TriMesh m = make_tshirt_mesh({.edge_length = 0.03});
  const double top = m.V.col(1).maxCoeff(), bottom = m.V.col(1).minCoeff();
  const double chest = bottom + 0.55 * (top - bottom);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const double y = m.V(v, 1);
    if (y < chest) {
      const double u = (chest - y) / (chest - bottom);  // 0 at the chest, 1 at the hem
      m.V(v, 1) = chest - 1.8 * (chest - y);
      m.V(v, 0) *= 1.0 + 0.35 * u * u;
      m.V(v, 2) *= 1.0 + 0.25 * u * u;
    }
  }
  return close_openings(m);
}

}  // namespace gg
