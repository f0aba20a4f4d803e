// A studio server running in the test process on a free loopback port, with its own workspace,
// and helpers for talking to it through cpp-httplib's client.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <Eigen/Core>  // before httplib: its <resolv.h> defines `_res`, a name inside Eigen
#include <nlohmann/json.hpp>

#include "gg/serve/studio_server.h"
#include "test_temp_dir.h"

#include <httplib.h>

namespace gg_test {

namespace fs = std::filesystem;

inline fs::path fresh_dir(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_serve_" + name);
}

class RunningServer {
 public:
  explicit RunningServer(gg::serve::ServeOptions o) {
    o.host = "127.0.0.1";
    o.port = 0;
    if (o.web_root.empty()) {
      o.web_root = o.workspace.parent_path() / "web";
      fs::create_directories(o.web_root);
      std::ofstream(o.web_root / "index.html") << "<!doctype html><title>studio</title>\n";
      std::ofstream(o.web_root / "studio.js") << "console.log('studio');\n";
    }
    server_ = std::make_unique<gg::serve::StudioServer>(o);
    port_ = server_->bind();
    thread_ = std::thread([this] { server_->listen(); });
  }
  ~RunningServer() {
    server_->stop();
    thread_.join();
  }
  int port() const { return port_; }
  std::unique_ptr<httplib::Client> client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_read_timeout(60, 0);
    c->set_connection_timeout(5, 0);
    return c;
  }

 private:
  std::unique_ptr<gg::serve::StudioServer> server_;
  std::thread thread_;
  int port_ = 0;
};

// The response is `status` with exactly one line of JSON {"error": "..."}.
inline void expect_error(const httplib::Result& r, int status, const std::string& what = "") {
  ASSERT_TRUE(r) << what << ": no response (" << httplib::to_string(r.error()) << ")";
  EXPECT_EQ(r->status, status) << what << ": " << r->body;
  ASSERT_FALSE(r->body.empty()) << what;
  EXPECT_EQ(r->body.find('\n'), r->body.size() - 1) << what << ": not one line: " << r->body;
  const auto j = nlohmann::json::parse(r->body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << what << ": " << r->body;
  ASSERT_TRUE(j.contains("error") && j["error"].is_string()) << what << ": " << r->body;
  EXPECT_FALSE(j["error"].get<std::string>().empty()) << what;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json; charset=utf-8") << what;
}

// Polls GET /api/jobs/{id} until `pred` holds or `seconds` pass; returns the last state.
template <typename Pred>
nlohmann::json wait_for_job(httplib::Client& c, const std::string& id, Pred pred, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  nlohmann::json j;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto r = c.Get("/api/jobs/" + id);
    if (r && r->status == 200) {
      j = nlohmann::json::parse(r->body);
      if (pred(j)) return j;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return j;
}

}  // namespace gg_test
