#include "gg/serve/studio_server.h"

#include <arpa/inet.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/pipeline/template_library.h"
#include "gg/render/pictures.h"
#include "gg/io/mesh_io.h"
#include "gg/serve/cloth_session.h"
#include "gg/serve/job_store.h"
#include "gg/serve/safe_name.h"
#include "gg/serve/sniff_type.h"

// Last: <resolv.h>, which httplib includes, defines `_res`, a parameter name inside Eigen.
#include <httplib.h>

namespace gg::serve {
namespace fs = std::filesystem;
using nlohmann::json;

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) == 1) return (ntohl(a.s_addr) >> 24) == 127;
  return false;
}

namespace {

// Content types carry a charset parameter on purpose: cpp-httplib compresses only the bare types
// (and picks Brotli at its slowest quality, seconds for a large body), which a loopback server
// does not need.
constexpr const char* kJson = "application/json; charset=utf-8";

// JSON text of j; bytes that are not UTF-8 (a file name in a request, percent-decoded) become
// U+FFFD instead of an exception.
std::string dump_line(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n"; }

// One line of JSON: {"error": "..."} (newlines in messages become spaces).
void send_error(httplib::Response& res, int status, std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  res.status = status;
  res.set_content(dump_line(json{{"error", message}}), kJson);
}

void send_json(httplib::Response& res, const json& j, int status = 200) {
  res.status = status;
  res.set_content(dump_line(j), kJson);
}

std::string mime_type(const fs::path& p) {
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"}, {".js", "application/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},   {".json", "application/json; charset=utf-8"},
      {".png", "image/png"},                 {".jpg", "image/jpeg"},
      {".svg", "image/svg+xml; charset=utf-8"},             {".glb", "model/gltf-binary"},
      {".obj", "model/obj"},                 {".mtl", "model/mtl"},
      {".map", "application/json; charset=utf-8"},          {".wasm", "application/wasm"},
      {".txt", "text/plain; charset=utf-8"}};
  const auto it = kTypes.find(p.extension().string());
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

bool read_file(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

// The host part of a Host header ("127.0.0.1:8080" -> "127.0.0.1", "[::1]:80" -> "::1").
std::string host_of(const std::string& h) {
  if (!h.empty() && h.front() == '[') {
    const auto e = h.find(']');
    return e == std::string::npos ? h : h.substr(1, e - 1);
  }
  return h.substr(0, h.find(':'));
}

}  // namespace

struct StudioServer::Impl {
  ServeOptions options;
  httplib::Server server;
  JobStore jobs;
  ClothSessions cloth;
  std::atomic<bool> stopping{false};
  // Each open stream (events, cloth frames) holds one of the server's threads: at most
  // kMaxStreams at once, so that the others stay free for the page's requests.
  static constexpr int kMaxStreams = 24;
  std::atomic<int> streams{0};
  // Counts a stream in; false (and a 429 answer) when kMaxStreams are open.
  bool open_stream(httplib::Response& res) {
    if (streams.fetch_add(1) >= kMaxStreams) {
      streams.fetch_sub(1);
      res.set_header("Retry-After", "5");
      send_error(res, 429, fmt::format("{} streams are open (events or cloth frames); close a page first", kMaxStreams));
      return false;
    }
    return true;
  }

  std::mutex templates_mutex;
  json templates;                            // the library listing, built on first use
  std::map<std::string, std::string> thumbs;  // name -> PNG bytes

  explicit Impl(ServeOptions o)
      : options(std::move(o)),
        jobs(JobStoreOptions{.workspace = options.workspace,
                             .garmentgen = options.garmentgen,
                             .max_queued = options.max_queued}),
        cloth(options.max_cloth_sessions, 30.0) {
    setup();
  }

  const json& template_list() {
    std::lock_guard lock(templates_mutex);
    if (!templates.is_null()) return templates;
    json list = json::array();
    list.push_back({{"name", "auto"},
                    {"description", "the built-in template whose front silhouette best matches the picture"}});
    for (const std::string& name : builtin_template_names()) {
      const TriMesh m = builtin_template(name);
      PictureOptions po;
      po.size = 160;
      const cv::Mat pic = render_turntable(m.V, m.F, 1, po).front();
      std::vector<unsigned char> png;
      cv::imencode(".png", pic, png);
      thumbs[name] = std::string(png.begin(), png.end());
      list.push_back({{"name", name},
                      {"vertices", m.V.rows()},
                      {"faces", m.F.rows()},
                      {"has_uvs", m.has_uvs()},
                      {"thumbnail", "/api/templates/" + name + "/thumbnail.png"}});
    }
    templates = std::move(list);
    return templates;
  }

  void setup();
  void post_job(const httplib::Request& req, httplib::Response& res);
  void job_events(const httplib::Request& req, httplib::Response& res);
  void job_file(const httplib::Request& req, httplib::Response& res);
  void start_cloth(const httplib::Request& req, httplib::Response& res);
  void cloth_frames(const httplib::Request& req, httplib::Response& res);
  void cloth_grab(const httplib::Request& req, httplib::Response& res);
  // The session named in the path, or an error answer and nullptr.
  std::shared_ptr<ClothSession> session_of(const httplib::Request& req, httplib::Response& res) {
    const std::string sid = req.matches[1].str();
    if (!is_job_id(sid)) {
      send_error(res, 400, fmt::format("'{}' is not a cloth session id (16 hexadecimal digits)", sid.substr(0, 40)));
      return nullptr;
    }
    auto s = cloth.get(sid);
    if (!s) send_error(res, 404, fmt::format("no cloth session {}", sid));
    return s;
  }
  bool check_job_id(const std::string& id, httplib::Response& res) {
    if (!is_job_id(id)) {
      send_error(res, 400, fmt::format("'{}' is not a job id (16 hexadecimal digits)", id.substr(0, 40)));
      return false;
    }
    return true;
  }
  void serve_static(const std::string& name, httplib::Response& res) {
    const auto file = is_output_name(name) ? resolve_inside(options.web_root, name) : std::nullopt;
    std::string body;
    if (!file || !read_file(*file, body)) {
      send_error(res, 404, fmt::format("no such page file '{}'", name.substr(0, 80)));
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::move(body), mime_type(*file));
  }
};

void StudioServer::Impl::setup() {
  auto& s = server;
  s.new_task_queue = [] { return new httplib::ThreadPool(48); };
  s.set_payload_max_length(options.max_upload_bytes);
  s.set_read_timeout(30, 0);
  s.set_write_timeout(10, 0);
  s.set_keep_alive_max_count(1000);

  // Errors httplib answers itself (unknown route, 413 body too large, ...) get the JSON body too;
  // ours already have one.
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    switch (res.status) {
      case 404: send_error(res, 404, fmt::format("no such resource: {} {}", req.method, req.path.substr(0, 80))); break;
      case 413: send_error(res, 413, "the request is larger than the upload limit"); break;
      case 400: send_error(res, 400, "malformed request"); break;
      default: send_error(res, res.status, fmt::format("HTTP {}", res.status));
    }
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      send_error(res, 500, fmt::format("internal error: {}", e.what()));
    } catch (...) {
      send_error(res, 500, "internal error");
    }
  });
  // A page on another site must not drive the studio: on loopback the Host must be a loopback
  // name (DNS rebinding), and requests that change state must come from the studio's own origin.
  const bool loopback = is_loopback_host(options.host);
  s.set_pre_routing_handler([loopback](const httplib::Request& req, httplib::Response& res) {
    const std::string host = req.get_header_value("Host");
    if (loopback && !host.empty() && !is_loopback_host(host_of(host))) {
      send_error(res, 403, fmt::format("host '{}' is not allowed (the studio answers loopback names only)", host.substr(0, 80)));
      return httplib::Server::HandlerResponse::Handled;
    }
    // Request bodies come with a Content-Length: a chunked upload could not be held to the size
    // limit before it is read (and is answered 400 by the HTTP library), a POST without either
    // is answered "malformed" by it.
    if (req.method == "POST" || req.method == "PUT" || req.method == "PATCH") {
      if (req.has_header("Transfer-Encoding")) {
        send_error(res, 411, "request bodies must be sent with a Content-Length, not chunked");
        return httplib::Server::HandlerResponse::Handled;
      }
      if (!req.has_header("Content-Length")) {
        send_error(res, 411, fmt::format("{} needs a Content-Length header (an empty body is fine: curl -d '')", req.method));
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    if (req.method != "GET" && req.method != "HEAD" && req.has_header("Origin")) {
      const std::string origin = req.get_header_value("Origin");
      if (origin != "http://" + host) {
        send_error(res, 403, fmt::format("cross-origin request from '{}' refused", origin.substr(0, 80)));
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  // --- the page ---
  s.Get("/", [this](const httplib::Request&, httplib::Response& res) { serve_static("index.html", res); });
  s.Get("/static/(.+)", [this](const httplib::Request& req, httplib::Response& res) {
    serve_static(req.matches[1].str(), res);
  });

  // --- jobs ---
  s.Post("/api/jobs", [this](const httplib::Request& req, httplib::Response& res) { post_job(req, res); });
  s.Get("/api/jobs", [this](const httplib::Request&, httplib::Response& res) { send_json(res, jobs.list()); });
  s.Get("/api/jobs/([^/]+)", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1].str();
    if (!check_job_id(id, res)) return;
    if (const auto j = jobs.get(id)) {
      send_json(res, *j);
    } else {
      send_error(res, 404, fmt::format("no job {}", id));
    }
  });
  s.Delete("/api/jobs/([^/]+)", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1].str();
    if (!check_job_id(id, res)) return;
    if (jobs.remove(id)) {
      send_json(res, {{"deleted", id}});
    } else {
      send_error(res, 404, fmt::format("no job {}", id));
    }
  });
  s.Get("/api/jobs/([^/]+)/events", [this](const httplib::Request& req, httplib::Response& res) { job_events(req, res); });
  s.Get("/api/jobs/([^/]+)/files/(.+)", [this](const httplib::Request& req, httplib::Response& res) { job_file(req, res); });

  // --- touch the cloth ---
  s.Post("/api/jobs/([^/]+)/cloth", [this](const httplib::Request& req, httplib::Response& res) { start_cloth(req, res); });
  s.Get("/api/cloth/([^/]+)/frames", [this](const httplib::Request& req, httplib::Response& res) { cloth_frames(req, res); });
  s.Post("/api/cloth/([^/]+)/grab", [this](const httplib::Request& req, httplib::Response& res) { cloth_grab(req, res); });
  s.Post("/api/cloth/([^/]+)/release", [this](const httplib::Request& req, httplib::Response& res) {
    if (auto session = session_of(req, res)) {
      session->release();
      send_json(res, {{"released", true}});
    }
  });
  s.Get("/api/cloth/([^/]+)", [this](const httplib::Request& req, httplib::Response& res) {
    if (auto session = session_of(req, res)) send_json(res, session->stats());
  });
  s.Delete("/api/cloth/([^/]+)", [this](const httplib::Request& req, httplib::Response& res) {
    if (session_of(req, res)) {
      cloth.remove(req.matches[1].str());
      send_json(res, {{"deleted", req.matches[1].str()}});
    }
  });

  // --- templates ---
  s.Get("/api/templates", [this](const httplib::Request&, httplib::Response& res) { send_json(res, template_list()); });
  s.Get("/api/templates/([^/]+)/thumbnail.png", [this](const httplib::Request& req, httplib::Response& res) {
    template_list();
    const std::string name = req.matches[1].str();
    std::lock_guard lock(templates_mutex);
    const auto it = thumbs.find(name);
    if (it == thumbs.end()) {
      send_error(res, 404, fmt::format("no built-in template '{}'", name.substr(0, 40)));
      return;
    }
    res.set_content(it->second, "image/png");
  });
}

void StudioServer::Impl::post_job(const httplib::Request& req, httplib::Response& res) {
  if (!req.is_multipart_form_data()) {
    send_error(res, 415, "POST /api/jobs expects multipart/form-data with an 'image' part");
    return;
  }
  for (const auto& [name, part] : req.files) {
    if (name != "image" && name != "template" && name != "options") {
      send_error(res, 400, fmt::format("unknown form field '{}' (expected image, template, options)", name.substr(0, 40)));
      return;
    }
    if (req.files.count(name) > 1) {
      send_error(res, 400, fmt::format("form field '{}' given more than once", name));
      return;
    }
  }
  if (!req.has_file("image")) {
    send_error(res, 400, "missing form field 'image' (a PNG or JPEG picture)");
    return;
  }
  JobInput in;
  const auto image = req.get_file_value("image");
  in.image = image.content;
  in.image_type = sniff_image(in.image);
  if (in.image_type.empty()) {
    send_error(res, 415, fmt::format("image{}: not a PNG or JPEG picture (checked by content)",
                                     image.filename.empty() ? "" : " '" + image.filename.substr(0, 60) + "'"));
    return;
  }
  if (req.has_file("template")) {
    const auto t = req.get_file_value("template");
    if (!t.filename.empty()) {
      in.template_file = t.content;
      in.template_type = sniff_mesh(t.content);
      if (in.template_type.empty()) {
        send_error(res, 415, fmt::format("template '{}': not an OBJ, PLY or GLB mesh (checked by content)", t.filename.substr(0, 60)));
        return;
      }
    } else {
      const auto& names = builtin_template_names();
      if (t.content != "auto" && std::find(names.begin(), names.end(), t.content) == names.end()) {
        std::string known = "auto";
        for (const auto& n : names) known += ", " + n;
        send_error(res, 400, fmt::format("template: unknown template '{}' (built-in: {})", t.content.substr(0, 40), known));
        return;
      }
      in.template_name = t.content;
    }
  }
  if (req.has_file("options")) {
    const std::string text = req.get_file_value("options").content;
    json o = json::parse(text, nullptr, false);
    if (o.is_discarded()) {
      send_error(res, 400, "options: not valid JSON");
      return;
    }
    in.options = std::move(o);
  }
  try {
    const std::string id = jobs.submit(in);
    res.set_header("Location", "/api/jobs/" + id);
    send_json(res, {{"id", id}}, 201);
  } catch (const QueueFullError& e) {
    res.set_header("Retry-After", "30");
    send_error(res, 429, e.what());
  } catch (const InvalidInputError& e) {
    send_error(res, 400, e.what());
  }
}

void StudioServer::Impl::job_events(const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1].str();
  if (!check_job_id(id, res)) return;
  if (!jobs.get(id)) {
    send_error(res, 404, fmt::format("no job {}", id));
    return;
  }
  if (!open_stream(res)) return;
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");
  std::uint64_t version = 0;
  res.set_chunked_content_provider("text/event-stream", [this, id, version](std::size_t, httplib::DataSink& sink) mutable {
    if (stopping) return false;
    const auto change = jobs.wait_change(id, version, std::chrono::milliseconds(1000));
    if (!change) {
      const std::string msg = "event: deleted\ndata: {\"id\":\"" + id + "\"}\n\n";
      sink.write(msg.data(), msg.size());
      sink.done();
      return true;
    }
    if (change->second == version) {
      // Keeps proxies from timing out and notices a client that went away.
      static constexpr char kPing[] = ": ping\n\n";
      return sink.write(kPing, sizeof(kPing) - 1);
    }
    version = change->second;
    const std::string msg = "event: job\ndata: " + change->first.dump() + "\n\n";
    if (!sink.write(msg.data(), msg.size())) return false;
    const std::string status = change->first["status"].get<std::string>();
    if (status == "done" || status == "failed") sink.done();
    return true;
  }, [this](bool) { streams.fetch_sub(1); });
}

void StudioServer::Impl::job_file(const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1].str(), name = req.matches[2].str();
  if (!check_job_id(id, res)) return;
  if (!is_output_name(name)) {
    send_error(res, 400, fmt::format("'{}' is not a file name (letters, digits, . _ -, at most one folder)", name.substr(0, 80)));
    return;
  }
  if (!jobs.get(id)) {
    send_error(res, 404, fmt::format("no job {}", id));
    return;
  }
  auto file = resolve_inside(jobs.output_dir(id), name);
  if (!file) file = resolve_inside(jobs.live_dir(id), name);
  std::string body;
  if (!file || !read_file(*file, body)) {
    send_error(res, 404, fmt::format("job {} has no file '{}'", id, name));
    return;
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_content(std::move(body), mime_type(*file));
}

void StudioServer::Impl::start_cloth(const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1].str();
  if (!check_job_id(id, res)) return;
  const auto job = jobs.get(id);
  if (!job) {
    send_error(res, 404, fmt::format("no job {}", id));
    return;
  }
  if ((*job)["status"] != "done") {
    send_error(res, 409, fmt::format("job {} is {}, not done: nothing to simulate yet", id, (*job)["status"].get<std::string>()));
    return;
  }
  // A job run with a body (generate --body) has the fitted body and the garment draped on it: the
  // session starts from the drape with the body as collider. Otherwise the garment hangs pinned.
  const std::filesystem::path dir = jobs.output_dir(id);
  const bool draped = std::filesystem::exists(dir / "body.obj") && std::filesystem::exists(dir / "draped.obj");
  const TriMesh garment = read_mesh(dir / (draped ? "draped.obj" : "garment.obj"));
  const TriMesh body = draped ? read_mesh(dir / "body.obj") : TriMesh{};
  try {
    const std::string sid = cloth.create(garment, body, ClothSessionOptions{});
    json d = cloth.get(sid)->description();
    d["session"] = sid;
    send_json(res, d, 201);
  } catch (const TooManySessionsError& e) {
    send_error(res, 429, e.what());
  }
}

void StudioServer::Impl::cloth_frames(const httplib::Request& req, httplib::Response& res) {
  auto session = session_of(req, res);
  if (!session) return;
  const std::string sid = req.matches[1].str();
  if (!open_stream(res)) return;
  res.set_header("Cache-Control", "no-cache");
  std::uint64_t seen = 0;
  res.set_chunked_content_provider("application/octet-stream",
                                   [this, session, sid, seen](std::size_t, httplib::DataSink& sink) mutable {
    if (stopping) return false;
    const auto frame = session->wait_frame(seen, std::chrono::milliseconds(1000));
    if (!frame) {
      if (!cloth.get(sid)) {
        sink.done();  // the session was closed
        return true;
      }
      return sink.is_writable();
    }
    seen = frame->first;
    return sink.write(frame->second.data(), frame->second.size());
  }, [this](bool) { streams.fetch_sub(1); });
}

void StudioServer::Impl::cloth_grab(const httplib::Request& req, httplib::Response& res) {
  auto session = session_of(req, res);
  if (!session) return;
  const json j = json::parse(req.body, nullptr, false);
  if (!j.is_object() || j.size() != 2 || !j.contains("vertex") || !j["vertex"].is_number_integer() ||
      !j.contains("target") || !j["target"].is_array() || j["target"].size() != 3 ||
      !std::all_of(j["target"].begin(), j["target"].end(), [](const json& x) { return x.is_number(); })) {
    send_error(res, 400, R"(grab expects {"vertex": integer, "target": [x, y, z]} and nothing else)");
    return;
  }
  // As a 64-bit number first: 2^32 + 3 must not become vertex 3.
  const auto vertex = j["vertex"].is_number_unsigned() ? static_cast<long long>(std::min<std::uint64_t>(
                                                             j["vertex"].get<std::uint64_t>(), 1ULL << 62))
                                                       : j["vertex"].get<long long>();
  if (vertex < 0 || vertex >= session->num_vertices()) {
    send_error(res, 400, fmt::format("vertex {} does not exist (the garment has {})", vertex, session->num_vertices()));
    return;
  }
  try {
    session->grab(static_cast<int>(vertex), {j["target"][0].get<double>(), j["target"][1].get<double>(),
                                             j["target"][2].get<double>()});
  } catch (const InvalidInputError& e) {
    send_error(res, 400, e.what());
    return;
  }
  send_json(res, {{"grabbed", vertex}});
}

StudioServer::StudioServer(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

StudioServer::~StudioServer() { stop(); }

int StudioServer::bind() {
  const ServeOptions& o = impl_->options;
  if (o.port == 0) {
    port_ = impl_->server.bind_to_any_port(o.host);
    if (port_ <= 0) throw IoError(fmt::format("{}: cannot listen on any port", o.host));
  } else {
    if (!impl_->server.bind_to_port(o.host, o.port)) {
      throw IoError(fmt::format("{}:{}: cannot listen (address in use or not available)", o.host, o.port));
    }
    port_ = o.port;
  }
  return port_;
}

void StudioServer::listen() { impl_->server.listen_after_bind(); }

void StudioServer::stop() {
  if (!impl_) return;
  impl_->stopping = true;
  impl_->server.stop();
}

}  // namespace gg::serve
