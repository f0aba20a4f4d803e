// "Touch the cloth": live cloth simulations of generated garments, run in the server (the project's
// one simulator, gg::sim::ClothSolver) and streamed to the page as binary frames, with the user's
// grab / move / release applied between frames.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "gg/core/errors.h"
#include "gg/mesh/tri_mesh.h"

#include "gg/sim/cloth.h"

namespace gg::serve {

struct ClothSessionOptions {
  double frame_dt = 1.0 / 60.0;  // simulated seconds per frame, stepped in real time
  int substeps = 4;              // solver substeps per frame (interactive: fewer than a drape)
  // XPBD stretch passes and (strain limit, body) rounds per substep: fewer than a drape (8 and 5),
  // which the live view does not need; a frame costs about 2/3 of the CPU time.
  int stretch_iterations = 4;
  int limit_iterations = 2;
  // Threads the solver uses: one steps a ~3K-vertex garment fastest on a busy machine (its many
  // small parallel loops would wait on worker threads other programs keep busy).
  int threads = 1;
  bool self_collision = false;   // off for interactivity
  double pin_top_fraction = 0.03;  // without a body: pin vertices this close (of the height) to the top
  double idle_timeout_s = 30.0;    // the simulation stops after this long without a request
};

// The solver parameters of an interactive session (the simulator's defaults, fewer substeps).
sim::ClothParams interactive_cloth_params(const ClothSessionOptions& options);

// Without a body: the vertices within `fraction` of the height from the top (#V by 3, Y up).
std::vector<int> top_vertices(const MatX3d& V, double fraction);

// One running simulation. Frames are encoded as: uint32 frame number, uint32 vertex count,
// float32 milliseconds the step took, uint32 vertices that moved > 0.3 mm, then 3 float32 per
// vertex (metres), all little-endian.
class ClothSession {
 public:
  // `garment`: the generated garment in metres (split at UV seams is fine: it is welded here).
  // `body`: a collider in the same frame, or empty (the garment is then pinned at its top).
  ClothSession(const TriMesh& garment, const TriMesh& body, const ClothSessionOptions& options);
  ~ClothSession();
  ClothSession(const ClothSession&) = delete;
  ClothSession& operator=(const ClothSession&) = delete;

  // What the page needs to draw it: welded vertex count, per-corner welded index and glTF UVs,
  // initial positions, pinned vertices, and the body mesh if any.
  nlohmann::json description() const;
  int num_vertices() const { return num_vertices_; }

  void grab(int vertex, const Eigen::Vector3d& target);  // throws InvalidInputError on a bad vertex
  void release();

  // Waits up to `timeout` for a frame newer than `seen`; returns its number and bytes.
  std::optional<std::pair<std::uint64_t, std::string>> wait_frame(std::uint64_t seen,
                                                                  std::chrono::milliseconds timeout);
  // Statistics: frames stepped, mean step ms, last frame stats.
  nlohmann::json stats() const;
  // Seconds since the last request touched the session (stream, grab, stats).
  double idle_seconds() const;
  void touch();
  void stop();

 private:
  void loop();

  std::unique_ptr<sim::ClothSolver> solver_;
  nlohmann::json description_;
  int num_vertices_ = 0;
  ClothSessionOptions options_;

  mutable std::mutex mutex_;
  std::condition_variable frame_ready_;
  std::string frame_;  // the latest encoded frame
  std::uint64_t frame_number_ = 0;
  double total_ms_ = 0.0;
  int last_moving_ = 0;
  double last_ms_ = 0.0;
  int grab_vertex_ = -1;
  Eigen::Vector3d grab_target_ = Eigen::Vector3d::Zero();
  bool grab_changed_ = false;
  std::chrono::steady_clock::time_point last_touch_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The server's sessions: bounded in number, dropped when idle.
class ClothSessions {
 public:
  ClothSessions(int max_sessions, double idle_timeout_s);
  ~ClothSessions();
  // Starts a session; throws QueueFullError-like TooManySessionsError when max_sessions run.
  std::string create(const TriMesh& garment, const TriMesh& body, const ClothSessionOptions& options);
  std::shared_ptr<ClothSession> get(const std::string& id);
  bool remove(const std::string& id);

 private:
  void reap();
  int max_sessions_;
  double idle_timeout_s_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<ClothSession>> sessions_;
};

class TooManySessionsError : public Error {
 public:
  using Error::Error;
};

}  // namespace gg::serve
