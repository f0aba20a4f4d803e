#include "gg/sim/drape.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/mesh/boundary_loops.h"

namespace gg::sim {

DrapeResult drape(const MatX3d& V, const MatX3i& F, const MatX3d& body_V, const MatX3i& body_F,
                  const std::vector<int>& pinned, const DrapeOptions& options,
                  const std::function<void(int, const FrameStats&)>& on_frame) {
  if (options.frames < 1) throw InvalidInputError("frames must be >= 1");
  if (!(options.fps > 0)) throw InvalidInputError("fps must be > 0");
  if (options.dressing.frames < 0 || !(options.dressing.max_inset >= 0)) {
    throw InvalidInputError("dressing frames and maximum inset must be >= 0");
  }
  DrapeResult r;
  const auto t0 = std::chrono::steady_clock::now();
  ClothSolver solver(V, F, options.cloth);
  if (body_V.rows() > 0 && body_F.rows() > 0) solver.set_body(body_V, body_F);
  solver.set_pinned(pinned);
  r.setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const int every =
      std::max(1, (options.frames + options.max_recorded_frames - 1) /
                      std::max(1, options.max_recorded_frames));
  const int n = solver.num_vertices();
  r.initially_inside = solver.measure().penetrating;
  const DressingOptions& dress = options.dressing;
  if (dress.enabled && dress.frames > 0 && body_V.rows() > 0 && body_F.rows() > 0) {
    r.dressing_inset = dressing_inset(solver, V, dress.max_inset);
    if (r.dressing_inset > 0) {
      r.dressing_frames = std::min(dress.frames, options.frames);
      solver.set_body_inset(r.dressing_inset);
      if (dress.gravity_off) solver.set_gravity(Eigen::Vector3d::Zero());
    }
  }
  for (int frame = 1; frame <= options.frames; ++frame) {
    const bool dressing = frame <= r.dressing_frames;
    if (dressing) {
      solver.set_body_inset_target(r.dressing_inset * (1.0 - double(frame) / r.dressing_frames));
    } else if (frame == r.dressing_frames + 1 && r.dressing_frames > 0) {
      solver.set_gravity(options.cloth.gravity);
    }
    const FrameStats s = solver.step(1.0 / options.fps);
    if (!solver.positions().allFinite()) {
      throw SolverError(fmt::format("cloth simulation diverged at frame {} (non-finite positions)",
                                    frame));
    }
    r.stats.push_back(s);
    if (on_frame) on_frame(frame, s);
    const bool is_static = !dressing && s.moving_vertices < options.static_fraction * n;
    const bool last = frame == options.frames || (options.until_static && is_static);
    if (frame % every == 0 || last) {
      r.recorded.push_back(solver.positions());
      r.recorded_frame.push_back(frame);
    }
    if (is_static && r.static_frame == 0) {
      r.reached_static = true;
      r.static_frame = frame;
    }
    if (options.until_static && is_static) break;
  }
  r.positions = solver.positions();
  return r;
}

double dressing_inset(const ClothSolver& solver, const MatX3d& X, double max_inset) {
  const double th = solver.params().thickness;
  double need = 0;
  bool inside = false;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const double d = solver.body_distance(X.row(i).transpose());
    if (d < 0) inside = true;
    need = std::max(need, th - d);
  }
  return inside ? std::min(need, max_inset) : 0.0;
}

std::vector<std::pair<std::string, std::string>> pin_group_names() {
  return {{"waistband", "the rim of the top opening (waist of trousers/skirts, neck of tops)"},
          {"top-rim", "same as waistband"},
          {"top-edge", "vertices within 1.5% of the garment's height of its top"},
          {"none", "no pins"}};
}

std::vector<int> pin_group(const MatX3d& V, const MatX3i& F, const std::string& name) {
  std::vector<int> out;
  if (name == "none") return out;
  if (name == "waistband" || name == "top-rim") {
    const auto loops = boundary_loops(V, F);
    double best = -std::numeric_limits<double>::infinity();
    const BoundaryLoop* top = nullptr;
    for (const auto& loop : loops) {
      if (loop.vertices.empty()) continue;
      double y = 0;
      for (int v : loop.vertices) y += V(v, 1);
      y /= loop.vertices.size();
      if (y > best) best = y, top = &loop;
    }
    if (!top) throw InvalidInputError("pin group '" + name + "': the garment has no openings");
    out = top->vertices;
    std::sort(out.begin(), out.end());
    return out;
  }
  if (name == "top-edge") {
    const double hi = V.col(1).maxCoeff(), lo = V.col(1).minCoeff();
    for (int i = 0; i < V.rows(); ++i) {
      if (V(i, 1) >= hi - 0.015 * (hi - lo)) out.push_back(i);
    }
    return out;
  }
  std::string known;
  for (const auto& [n, what] : pin_group_names()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidInputError(fmt::format("unknown pin group '{}' (expected a file or one of: {})", name,
                                      known));
}

std::vector<int> read_pin_file(const std::filesystem::path& path, int num_vertices) {
  const std::string text = read_text_file(path);
  std::vector<int> out;
  std::istringstream lines(text);
  std::string line;
  int line_no = 0;
  while (std::getline(lines, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream words(line);
    std::string w;
    while (words >> w) {
      std::size_t used = 0;
      long long v = -1;
      try {
        v = std::stoll(w, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != w.size()) {
        throw InvalidInputError(fmt::format("{}: line {}: '{}' is not a vertex index",
                                            path.string(), line_no, w));
      }
      if (v < 0 || v >= num_vertices) {
        throw InvalidInputError(fmt::format("{}: line {}: vertex {} is not in the garment ({} vertices)",
                                            path.string(), line_no, v, num_vertices));
      }
      out.push_back(static_cast<int>(v));
    }
  }
  if (out.empty()) throw InvalidInputError(path.string() + ": no vertex indices");
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace gg::sim
