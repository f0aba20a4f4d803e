#include "gg/serve/cloth_session.h"

#include <algorithm>
#include <cstring>
#include <random>

#include <fmt/core.h>

#include "gg/core/parallel.h"
#include "gg/mesh/weld.h"

namespace gg::serve {
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // little-endian hosts only (x86-64, arm64)
  out.append(b, sizeof(T));
}

}  // namespace

sim::ClothParams interactive_cloth_params(const ClothSessionOptions& options) {
  sim::ClothParams p;
  p.substeps = options.substeps;
  p.stretch_iterations = options.stretch_iterations;
  p.limit_iterations = options.limit_iterations;
  p.self_collision = options.self_collision;
  return p;
}

std::vector<int> top_vertices(const MatX3d& V, double fraction) {
  std::vector<int> top;
  const double ymax = V.col(1).maxCoeff(), ymin = V.col(1).minCoeff();
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (V(v, 1) >= ymax - fraction * (ymax - ymin)) top.push_back(int(v));
  return top;
}

ClothSession::ClothSession(const TriMesh& garment, const TriMesh& body, const ClothSessionOptions& options)
    : options_(options), last_touch_(Clock::now()) {
  const WeldResult w = weld_positions(garment.V, garment.F, 1e-7);
  num_vertices_ = int(w.V.rows());
  solver_ = std::make_unique<sim::ClothSolver>(w.V, w.F, interactive_cloth_params(options));
  std::vector<int> pinned;
  if (body.F.rows() > 0) {
    solver_->set_body(body.V, body.F);
  } else {
    pinned = top_vertices(w.V, options.pin_top_fraction);
    solver_->set_pinned(pinned);
  }

  json corners = json::array(), uvs = json::array(), positions = json::array();
  for (Eigen::Index f = 0; f < w.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      corners.push_back(w.F(f, k));
      if (garment.has_uvs()) {
        uvs.push_back(garment.UV(garment.FUV(f, k), 0));
        uvs.push_back(1.0 - garment.UV(garment.FUV(f, k), 1));  // glTF's texture origin: top-left
      }
    }
  }
  for (Eigen::Index v = 0; v < w.V.rows(); ++v)
    for (int k = 0; k < 3; ++k) positions.push_back(float(w.V(v, k)));
  description_ = {{"vertices", num_vertices_}, {"faces", w.F.rows()}, {"corners", corners},
                  {"positions", positions},    {"pinned", pinned},    {"frame_dt", options.frame_dt}};
  description_["uvs"] = garment.has_uvs() ? uvs : json(nullptr);
  if (body.F.rows() > 0) {
    json bp = json::array(), bf = json::array();
    for (Eigen::Index v = 0; v < body.V.rows(); ++v)
      for (int k = 0; k < 3; ++k) bp.push_back(float(body.V(v, k)));
    for (Eigen::Index f = 0; f < body.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) bf.push_back(body.F(f, k));
    description_["body"] = {{"positions", bp}, {"faces", bf}};
  } else {
    description_["body"] = nullptr;
  }
  thread_ = std::thread([this] { run_with_threads(options_.threads, [this] { loop(); }); });
}

ClothSession::~ClothSession() { stop(); }

void ClothSession::stop() {
  stop_ = true;
  frame_ready_.notify_all();
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

json ClothSession::description() const { return description_; }

void ClothSession::grab(int vertex, const Eigen::Vector3d& target) {
  if (vertex < 0 || vertex >= num_vertices_) {
    throw InvalidInputError(fmt::format("vertex {} does not exist (the garment has {})", vertex, num_vertices_));
  }
  if (!target.allFinite() || target.cwiseAbs().maxCoeff() > 100.0) {
    throw InvalidInputError("target must be three finite coordinates within 100 m");
  }
  std::lock_guard lock(mutex_);
  grab_vertex_ = vertex;
  grab_target_ = target;
  grab_changed_ = true;
  last_touch_ = Clock::now();
}

void ClothSession::release() {
  std::lock_guard lock(mutex_);
  grab_vertex_ = -1;
  grab_changed_ = true;
  last_touch_ = Clock::now();
}

void ClothSession::touch() {
  std::lock_guard lock(mutex_);
  last_touch_ = Clock::now();
}

double ClothSession::idle_seconds() const {
  std::lock_guard lock(mutex_);
  return std::chrono::duration<double>(Clock::now() - last_touch_).count();
}

std::optional<std::pair<std::uint64_t, std::string>> ClothSession::wait_frame(std::uint64_t seen,
                                                                            std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  last_touch_ = Clock::now();
  frame_ready_.wait_for(lock, timeout, [&] { return stop_ || frame_number_ > seen; });
  if (frame_number_ <= seen) return std::nullopt;
  return std::make_pair(frame_number_, frame_);
}

json ClothSession::stats() const {
  std::lock_guard lock(mutex_);
  return {{"frames", frame_number_},
          {"mean_step_ms", frame_number_ ? total_ms_ / double(frame_number_) : 0.0},
          {"last_step_ms", last_ms_},
          {"moving_vertices", last_moving_},
          {"grabbed", grab_vertex_},
          {"vertices", num_vertices_}};
}

void ClothSession::loop() {
  auto next = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.frame_dt));
  while (!stop_) {
    {
      std::lock_guard lock(mutex_);
      // Nobody watches (the tab was closed): stop using the CPU; the session is dropped later.
      if (std::chrono::duration<double>(Clock::now() - last_touch_).count() > options_.idle_timeout_s) break;
      if (grab_changed_) {
        grab_changed_ = false;
        if (grab_vertex_ >= 0) {
          solver_->grab(grab_vertex_, grab_target_);
        } else {
          solver_->release();
        }
      }
    }
    const sim::FrameStats st = solver_->step(options_.frame_dt);
    const MatX3d& X = solver_->positions();
    std::string f;
    f.reserve(16 + 12 * std::size_t(X.rows()));
    {
      std::lock_guard lock(mutex_);
      put<std::uint32_t>(f, std::uint32_t(frame_number_ + 1));
    }
    put<std::uint32_t>(f, std::uint32_t(X.rows()));
    put<float>(f, float(st.ms));
    put<std::uint32_t>(f, std::uint32_t(st.moving_vertices));
    for (Eigen::Index v = 0; v < X.rows(); ++v)
      for (int k = 0; k < 3; ++k) put<float>(f, float(X(v, k)));
    {
      std::lock_guard lock(mutex_);
      frame_ = std::move(f);
      ++frame_number_;
      total_ms_ += st.ms;
      last_ms_ = st.ms;
      last_moving_ = st.moving_vertices;
    }
    frame_ready_.notify_all();
    // Real time: one frame per frame_dt, or as fast as the solver goes when it is slower.
    next += period;
    const auto now = Clock::now();
    if (next < now) next = now;
    std::this_thread::sleep_until(next);
  }
}

ClothSessions::ClothSessions(int max_sessions, double idle_timeout_s)
    : max_sessions_(max_sessions), idle_timeout_s_(idle_timeout_s) {}

ClothSessions::~ClothSessions() {
  std::lock_guard lock(mutex_);
  for (auto& [id, s] : sessions_) s->stop();
}

void ClothSessions::reap() {
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    if (it->second->idle_seconds() > idle_timeout_s_) {
      it->second->stop();
      it = sessions_.erase(it);
    } else {
      ++it;
    }
  }
}

std::string ClothSessions::create(const TriMesh& garment, const TriMesh& body, const ClothSessionOptions& options) {
  {
    std::lock_guard lock(mutex_);
    reap();
    if (int(sessions_.size()) >= max_sessions_) {
      throw TooManySessionsError(fmt::format("{} cloth sessions are running; close one first", sessions_.size()));
    }
  }
  auto s = std::make_shared<ClothSession>(garment, body, options);
  std::random_device rd;
  const std::string id = fmt::format("{:016x}", (std::uint64_t(rd()) << 32) ^ rd());
  std::lock_guard lock(mutex_);
  sessions_[id] = std::move(s);
  return id;
}

std::shared_ptr<ClothSession> ClothSessions::get(const std::string& id) {
  std::lock_guard lock(mutex_);
  reap();
  const auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second;
}

bool ClothSessions::remove(const std::string& id) {
  std::shared_ptr<ClothSession> s;
  {
    std::lock_guard lock(mutex_);
    const auto it = sessions_.find(id);
    if (it == sessions_.end()) return false;
    s = it->second;
    sessions_.erase(it);
  }
  s->stop();
  return true;
}

}  // namespace gg::serve
