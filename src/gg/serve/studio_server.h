// `garmentgen serve`: the studio's HTTP server (cpp-httplib). It serves the page from a folder of
// built web files and the JSON API of docs/SERVE.md: jobs (upload, list, state, server-sent events,
// outputs, delete), the template library, and live cloth sessions. Loopback only by default.
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

namespace gg::serve {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                     // 0: any free port (see StudioServer::port)
  std::filesystem::path workspace;     // jobs and their results, kept across restarts
  std::filesystem::path web_root;      // index.html and the bundled scripts of the page
  std::filesystem::path garmentgen;    // the executable that runs `generate` for each job
  std::size_t max_upload_bytes = 20u << 20;  // whole request body; larger -> 413
  std::size_t max_queued = 8;                // waiting jobs; more -> 429
  int max_cloth_sessions = 4;                // live simulations at once; more -> 429
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

class StudioServer {
 public:
  // Opens the workspace (loading earlier jobs) and sets up the routes. Throws IoError when the
  // workspace cannot be created.
  explicit StudioServer(ServeOptions options);
  ~StudioServer();
  StudioServer(const StudioServer&) = delete;
  StudioServer& operator=(const StudioServer&) = delete;

  // Binds the listening socket; throws IoError when the address is taken or invalid. Returns the
  // port (the chosen one when options.port is 0).
  int bind();
  // Serves until stop() (call bind() first).
  void listen();
  // Makes listen() return; streams end within about a second.
  void stop();
  int port() const { return port_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace gg::serve
