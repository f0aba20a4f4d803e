#include "gg/render/antialias.h"

#include <algorithm>
#include <memory>
#include <array>
#include <cstdint>
#include <unordered_map>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/render/gradient_scatter.h"

namespace gg {
namespace {

constexpr int kRowsPerChunk = 8;

// One examined pixel pair whose silhouette edge crosses between the centres.
struct Crossing {
  int a_pix = 0, b_pix = 0;          // front pixel A, other pixel B
  double t = 0.0;                    // crossing parameter, 0 at A's centre, 1 at B's
  double dt = 1.0;                   // 0 where t was clamped into [0, 1]
  int va = -1, vb = -1;              // edge vertices
  double r = 0.0;                    // crossing point = (1 - r) va + r vb
  double k = 0.0;                    // d(along) / d(across) of the edge
  double sgn = 1.0;                  // +1 when B lies in the + direction from A
  int axis = 0;                      // 0: horizontal pair, 1: vertical pair
};

struct Context {
  const RasterOutput& rast;
  const Eigen::Ref<const MatX3i>& F;
  const Connectivity& topo;
  const std::vector<Eigen::Vector2d>& screen;
};

double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Best silhouette edge found so far for one pair.
struct Best {
  int face = -1, edge = -1;
  double t = 0.0, r = 0.0, k = 0.0;
  double out = 0.0;  // how far the crossing lies outside the segment
};

// Each edge is handled by the pairs across its major direction only (more vertical edges by
// horizontal pairs and vice versa), so a pixel never counts one edge twice and the crossing is
// well conditioned. The crossing may lie up to kSnapSlack outside the segment: coverage comes
// from snapped coordinates, the crossing from exact ones.
constexpr double kSnapSlack = 0.02;

// only_edge >= 0: consider that edge alone and accept it without the silhouette test.
void search_face(const Context& ctx, int T, int axis, double along_a, double across, double sgn,
                 Best* best, int only_edge = -1) {
  for (int e = 0; e < 3; ++e) {
    if (only_edge >= 0 && e != only_edge) continue;
    const int ia = ctx.F(T, e), ib = ctx.F(T, (e + 1) % 3), ic = ctx.F(T, (e + 2) % 3);
    const Eigen::Vector2d& sa = ctx.screen[ia];
    const Eigen::Vector2d& sb = ctx.screen[ib];
    const double ua = axis == 0 ? sa.x() : sa.y(), ub = axis == 0 ? sb.x() : sb.y();
    const double wa = (axis == 0 ? sa.y() : sa.x()) - across;
    const double wb = (axis == 0 ? sb.y() : sb.x()) - across;
    const double d_across = std::abs(wb - wa), d_along = std::abs(ub - ua);
    if (axis == 0 ? d_across < d_along : d_across <= d_along) continue;
    if (d_across == 0.0) continue;
    if (wa * wb > 0.0) continue;
    const double r = wa / (wa - wb);
    const double x = ua + r * (ub - ua);
    const double t = sgn * (x - along_a);
    const double outside = t < 0.0 ? -t : (t > 1.0 ? t - 1.0 : 0.0);
    const double limit = best->face < 0 ? kSnapSlack : best->out;
    if (outside > limit || (best->face >= 0 && outside == best->out)) continue;
    const int io = ctx.topo.opposite(T, e);
    if (only_edge < 0 && io >= 0 && orient(sa, sb, ctx.screen[ic]) * orient(sa, sb, ctx.screen[io]) < 0.0)
      continue;  // the neighbour continues the surface: not a silhouette
    best->face = T;
    best->edge = e;
    best->out = outside;
    best->t = std::clamp(t, 0.0, 1.0);
    best->r = r;
    best->k = (ub - ua) / (wb - wa);
  }
}

// p is the left/upper pixel, q its right/lower neighbour along `axis`.
bool analyse_pair(const Context& ctx, int width, std::size_t p, std::size_t q, int axis,
                  Crossing* out) {
  const int tp = ctx.rast.tri[p], tq = ctx.rast.tri[q];
  if (tp == tq) return false;
  bool p_front;
  if (tq < 0) {
    p_front = true;
  } else if (tp < 0) {
    p_front = false;
  } else {
    const double dp = ctx.rast.depth[p], dq = ctx.rast.depth[q];
    p_front = dp < dq || (dp == dq && tp < tq);
  }
  const std::size_t A = p_front ? p : q, B = p_front ? q : p;
  const int T = ctx.rast.tri[A];
  // Centre of A along the pair and the fixed coordinate across it.
  const int ax = int(A % width), ay = int(A / width);
  const double along_a = axis == 0 ? ax + 0.5 : ay + 0.5;
  const double across = axis == 0 ? ay + 0.5 : ax + 0.5;
  const double sgn = p_front ? 1.0 : -1.0;
  Best best;
  const int TB = ctx.rast.tri[B];
  int shared = -1;
  for (int e = 0; e < 3; ++e)
    if (TB >= 0 && ctx.topo.adjacent(T, e) == TB) shared = e;
  if (shared >= 0) {
    // An interior edge: blend across it too, so that flat-shaded images stay continuous.
    search_face(ctx, T, axis, along_a, across, sgn, &best, shared);
    if (best.face < 0) return false;
  } else {
    // The silhouette edge may belong to a face near a silhouette vertex: search two rings.
    search_face(ctx, T, axis, along_a, across, sgn, &best);
    bool touching = false;  // T and B's triangle meet at a vertex: both on the visible surface
    for (int i = 0; i < 3 && TB >= 0; ++i)
      for (int j = 0; j < 3; ++j) touching |= ctx.F(T, i) == ctx.F(TB, j);
    for (int e = 0; e < 3 && best.face < 0 && !touching; ++e) {
      const int n1 = ctx.topo.adjacent(T, e);
      if (n1 < 0) continue;
      search_face(ctx, n1, axis, along_a, across, sgn, &best);
      for (int e2 = 0; e2 < 3; ++e2) {
        const int n2 = ctx.topo.adjacent(n1, e2);
        if (n2 >= 0 && n2 != T) search_face(ctx, n2, axis, along_a, across, sgn, &best);
      }
    }
    if (best.face < 0) return false;
  }
  out->a_pix = int(A);
  out->b_pix = int(B);
  out->t = best.t;
  out->dt = best.out == 0.0 ? 1.0 : 0.0;
  out->va = ctx.F(best.face, best.edge);
  out->vb = ctx.F(best.face, (best.edge + 1) % 3);
  out->r = best.r;
  out->k = best.k;
  out->sgn = sgn;
  out->axis = axis;
  return true;
}

void screen_positions(const Eigen::Ref<const MatX4d>& clip, int W, int H,
                      std::vector<Eigen::Vector2d>* out) {
  std::vector<Eigen::Vector2d>& s = *out;
  s.resize(clip.rows());
  parallel_for(s.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double w = clip(i, 3);
      s[i] = Eigen::Vector2d((clip(i, 0) / w + 1.0) * 0.5 * W, (1.0 - clip(i, 1) / w) * 0.5 * H);
    }
  }, 4096);
}

}  // namespace

// Crossings of the last forward pass, each pair analysed once, listed per chunk of
// kRowsPerChunk rows in pixel order (pair (pix, pix + 1) before (pix, pix + W)), so nothing
// depends on the thread count. A crossing touches pixels of its chunk's rows and at most the
// first row of the next chunk, so the chunks of one parity never touch the same pixel: blending
// and its backward run over the crossing lists, even chunks in parallel, then odd ones.
struct Antialiaser::Impl {
  int width = 0, height = 0;
  std::size_t chunks = 0;
  std::vector<Eigen::Vector2d> screen;
  std::vector<std::vector<Crossing>> lists;
  render_detail::GradientScatter<2> scatter;

  void analyse(const Context& ctx, bool background_pairs_only) {
    const int W = width, H = height;
    chunks = num_chunks(H, kRowsPerChunk);
    if (lists.size() < chunks) lists.resize(chunks);
    parallel_chunks(H, kRowsPerChunk, [&](std::size_t chunk, std::size_t b, std::size_t e) {
      auto& out = lists[chunk];
      out.clear();
      Crossing c;
      const int* tri = ctx.rast.tri.data();
      for (int y = int(b); y < int(e); ++y) {
        const std::size_t row = std::size_t(y) * W;
        const bool last_row = y + 1 >= H;
        for (int x = 0; x < W; ++x) {
          const std::size_t pix = row + x;
          const int t = tri[pix];
          // Most pairs have one triangle (or background) on both sides: nothing to analyse.
          auto wanted = [&](int u) {
            return u != t && (!background_pairs_only || u < 0 || t < 0);
          };
          if (x + 1 < W && wanted(tri[pix + 1]) && analyse_pair(ctx, W, pix, pix + 1, 0, &c))
            out.push_back(c);
          if (!last_row && wanted(tri[pix + W]) && analyse_pair(ctx, W, pix, pix + W, 1, &c))
            out.push_back(c);
        }
      }
    });
  }

  // Calls f(chunk, crossing) for every crossing, the chunks of one parity in parallel.
  template <typename Fn>
  void for_each_crossing(Fn&& f) const {
    for (std::size_t parity = 0; parity < 2; ++parity) {
      const std::size_t n = (chunks + 1 - parity) / 2;
      parallel_for(n, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          const std::size_t chunk = 2 * i + parity;
          for (const Crossing& c : lists[chunk]) f(chunk, c);
        }
      }, 1);
    }
  }
};

namespace {

// The receiving pixel of a crossing and its blend weight toward the other pixel's colour.
inline void receiver(const Crossing& c, std::size_t* recv, std::size_t* src, double* weight,
                     double* dweight_dt) {
  if (c.t > 0.5) {
    *recv = c.b_pix, *src = c.a_pix, *weight = c.t - 0.5, *dweight_dt = 1.0;
  } else {
    *recv = c.a_pix, *src = c.b_pix, *weight = 0.5 - c.t, *dweight_dt = -1.0;
  }
}

}  // namespace

Antialiaser::Antialiaser() : impl_(std::make_unique<Impl>()) {}
Antialiaser::~Antialiaser() = default;
Antialiaser::Antialiaser(const Antialiaser&) : impl_(std::make_unique<Impl>()) {}
Antialiaser& Antialiaser::operator=(const Antialiaser&) {
  impl_ = std::make_unique<Impl>();
  return *this;
}

void Antialiaser::forward(const std::vector<double>& color, int channels,
                          const RasterOutput& rast, const Eigen::Ref<const MatX4d>& clip,
                          const Eigen::Ref<const MatX3i>& F, const Connectivity& topology,
                          std::vector<double>* out, bool background_pairs_only) {
  const int W = rast.width, H = rast.height, C = channels;
  if (color.size() != std::size_t(rast.num_pixels()) * C)
    throw InvalidInputError("antialias: colour buffer size does not match the image");
  Impl& m = *impl_;
  m.width = W;
  m.height = H;
  screen_positions(clip, W, H, &m.screen);
  const Context ctx{rast, F, topology, m.screen};
  m.analyse(ctx, background_pairs_only);
  *out = color;
  m.for_each_crossing([&](std::size_t, const Crossing& c) {
    std::size_t recv, src;
    double w, dw;
    receiver(c, &recv, &src, &w, &dw);
    for (int ch = 0; ch < C; ++ch)
      (*out)[recv * C + ch] += w * (color[src * C + ch] - color[recv * C + ch]);
  });
}

void Antialiaser::backward(const std::vector<double>& color, int channels,
                           const Eigen::Ref<const MatX4d>& clip, const std::vector<double>& d_out,
                           std::vector<double>* d_color, MatX4d* d_clip) {
  Impl& m = *impl_;
  const int W = m.width, H = m.height, C = channels;
  if (d_out.size() != std::size_t(W) * H * C || color.size() != d_out.size())
    throw InvalidInputError("antialias_backward: buffer sizes do not match the image");
  *d_color = d_out;
  m.scatter.reset(m.chunks);
  m.for_each_crossing([&](std::size_t chunk, const Crossing& c) {
    std::size_t recv, src;
    double w, dw;
    receiver(c, &recv, &src, &w, &dw);
    double gw = 0.0;
    for (int ch = 0; ch < C; ++ch) {
      const double g = d_out[recv * C + ch];
      (*d_color)[recv * C + ch] -= w * g;
      (*d_color)[src * C + ch] += w * g;
      gw += g * (color[src * C + ch] - color[recv * C + ch]);
    }
    const double gx = gw * dw * c.dt * c.sgn;  // dL/d(crossing position along the pair)
    if (gx == 0.0) return;
    const double ga_along = gx * (1.0 - c.r), gb_along = gx * c.r;
    const double ga_across = -gx * c.k * (1.0 - c.r), gb_across = -gx * c.k * c.r;
    if (c.axis == 0) {
      m.scatter.add(chunk, c.va, {ga_along, ga_across});
      m.scatter.add(chunk, c.vb, {gb_along, gb_across});
    } else {
      m.scatter.add(chunk, c.va, {ga_across, ga_along});
      m.scatter.add(chunk, c.vb, {gb_across, gb_along});
    }
  });
  m.scatter.merge([&](int v, const std::array<double, 2>& g) {
    const double x = clip(v, 0), y = clip(v, 1), w = clip(v, 3);
    (*d_clip)(v, 0) += g[0] * 0.5 * W / w;
    (*d_clip)(v, 1) += -g[1] * 0.5 * H / w;
    (*d_clip)(v, 3) += -g[0] * 0.5 * W * x / (w * w) + g[1] * 0.5 * H * y / (w * w);
  });
}

}  // namespace gg
