// The studio's JSON API over real HTTP (cpp-httplib's client): every error path of docs/SERVE.md,
// the job queue with a stand-in program, cancellation, persistence across restarts, server-sent
// events, and a client that goes away mid-stream.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>

#include <opencv2/imgcodecs.hpp>

#include "gg/io/mesh_io.h"
#include "gg/pipeline/example_image.h"
#include "gg/pipeline/template_library.h"
#include "serve/serve_fixture.h"

using namespace gg_test;
using nlohmann::json;

namespace {

std::string png_bytes(int height = 200) {
  std::vector<unsigned char> buf;
  cv::imencode(".png", gg::make_example_photo("tshirt", height), buf);
  return std::string(buf.begin(), buf.end());
}

// A stand-in for garmentgen: starts a grandchild (to check that stopping a job stops its whole
// process group), records its pid, and sleeps.
fs::path sleepy_program(const fs::path& dir) {
  const fs::path p = dir / "sleepy.sh";
  std::ofstream(p) << "#!/bin/sh\nsleep 60 &\necho $! >> '" << (dir / "pids").string() << "'\nwait\n";
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

bool process_alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return false;
  std::string pid_s, comm, state;
  stat >> pid_s >> comm >> state;
  return state != "Z" && state != "X";
}

gg::serve::ServeOptions options_in(const fs::path& dir) {
  gg::serve::ServeOptions o;
  o.workspace = dir / "workspace";
  o.garmentgen = GG_CLI_PATH;
  return o;
}

httplib::Result post_job(httplib::Client& c, const httplib::MultipartFormDataItems& items) {
  return c.Post("/api/jobs", items);
}

}  // namespace

TEST(ServeApi, PageAndStaticFiles) {
  const fs::path d = fresh_dir("page");
  RunningServer s(options_in(d));
  auto c = s.client();
  auto r = c->Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("<title>studio"), std::string::npos);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  r = c->Get("/static/studio.js");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
  // Served uncompressed even to a client that asks for Brotli (cpp-httplib's Brotli is slow).
  r = c->Get("/static/studio.js", {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->has_header("Content-Encoding"));
  std::ofstream(d / "secret.txt") << "secret";
  expect_error(c->Get("/static/../secret.txt"), 404, "static ..");
  expect_error(c->Get("/static/..%2Fsecret.txt"), 404, "static encoded ..");
  expect_error(c->Get("/static/%2Fetc%2Fpasswd"), 404, "static absolute");
  expect_error(c->Get("/static/nothing.js"), 404, "static missing");
  expect_error(c->Get("/no/such/route"), 404, "unknown route");
}

TEST(ServeApi, UploadErrors) {
  const fs::path d = fresh_dir("upload");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  o.max_upload_bytes = 256 * 1024;
  RunningServer s(o);
  auto c = s.client();
  const std::string png = png_bytes(120);

  expect_error(c->Post("/api/jobs", "{}", "application/json"), 415, "not multipart");
  expect_error(post_job(*c, {{"options", "{}", "", ""}}), 400, "no image");
  expect_error(post_job(*c, {{"image", "<html>I am not a picture</html>", "photo.png", "image/png"}}), 415,
               "image by name only");
  expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}, {"template", "ballgown", "", ""}}), 400,
               "unknown template");
  expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}, {"template", "GIF89a....", "t.obj", ""}}),
               415, "template file by name only");
  expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}, {"options", "{iterations: 3", "", ""}}),
               400, "options not JSON");
  expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}, {"options", R"({"out": "/"})", "", ""}}),
               400, "unknown option");
  expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}, {"options", R"({"iterations": -5})", "", ""}}),
               400, "bad iterations");
  expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}, {"cmd", "rm -rf /", "", ""}}), 400,
               "unknown field");
  expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}, {"image", png, "q.png", "image/png"}}), 400,
               "two images");
  expect_error(post_job(*c, {{"image", std::string(300 * 1024, 'x'), "big.png", "image/png"}}), 413, "too large");
  // None of the refused uploads made a job.
  const auto r = c->Get("/api/jobs");
  ASSERT_TRUE(r);
  EXPECT_EQ(json::parse(r->body).size(), 0u);
  // The server is still fine.
  const auto ok = post_job(*c, {{"image", png, "p.png", "image/png"}, {"template", "tshirt", "", ""}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 201) << ok->body;
}

TEST(ServeApi, PathParameters) {
  const fs::path d = fresh_dir("paths");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  RunningServer s(o);
  auto c = s.client();
  const auto created = post_job(*c, {{"image", png_bytes(120), "p.png", "image/png"}});
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201);
  const std::string id = json::parse(created->body)["id"];
  std::ofstream(d / "workspace" / "jobs" / id / "out.txt") << "outside the outputs";

  expect_error(c->Get("/api/jobs/not-an-id"), 400, "bad id");
  expect_error(c->Get("/api/jobs/0123456789abcdef"), 404, "unknown id");
  expect_error(c->Get("/api/jobs/..%2F..%2Fetc"), 404, "encoded slashes in the id");
  expect_error(c->Delete("/api/jobs/zzzz"), 400, "bad id delete");
  expect_error(c->Delete("/api/jobs/0123456789abcdef"), 404, "unknown id delete");
  expect_error(c->Get("/api/jobs/0123456789abcdef/events"), 404, "unknown id events");
  const std::string files = "/api/jobs/" + id + "/files/";
  expect_error(c->Get(files + "..%2Fjob.json"), 400, "encoded ..");
  expect_error(c->Get(files + "..%2F..%2F..%2Fout.txt"), 400, "encoded .. deeper");
  expect_error(c->Get(files + "%2Fetc%2Fpasswd"), 400, "absolute");
  expect_error(c->Get(files + "renders/..%2F..%2Fjob.json"), 400, "nested ..");
  expect_error(c->Get(files + "a%00b"), 400, "NUL");
  expect_error(c->Get(files + "job.json"), 404, "job.json is not an output");
  expect_error(c->Get(files + "garment.glb"), 404, "not made yet");
  expect_error(c->Get("/api/templates/..%2F..%2Fx/thumbnail.png"), 404, "template traversal");
  expect_error(c->Get("/api/templates/ballgown/thumbnail.png"), 404, "unknown template");
  expect_error(c->Post("/api/jobs/" + id + "/cloth"), 409, "cloth of a job that is not done");
  expect_error(c->Post("/api/jobs/0123456789abcdef/cloth"), 404, "cloth of an unknown job");
  expect_error(c->Get("/api/cloth/..%2F..%2Fx/frames"), 404, "session traversal");
  expect_error(c->Get("/api/cloth/nope/frames"), 400, "bad session id");
  expect_error(c->Get("/api/cloth/0123456789abcdef"), 404, "unknown session");
  expect_error(c->Post("/api/cloth/0123456789abcdef/grab", R"({"vertex": 1, "target": [0, 0, 0]})", "application/json"),
               404, "grab in an unknown session");
}

TEST(ServeApi, HostAndOriginChecks) {
  const fs::path d = fresh_dir("host");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  RunningServer s(o);
  auto c = s.client();
  expect_error(c->Get("/api/jobs", {{"Host", "evil.example"}}), 403, "rebinding host");
  auto r = c->Get("/api/jobs", {{"Host", "localhost:" + std::to_string(s.port())}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  httplib::Headers foreign = {{"Origin", "http://evil.example"}};
  expect_error(c->Post("/api/jobs", foreign, httplib::MultipartFormDataItems{{"image", png_bytes(120), "p.png", ""}}),
               403, "cross-origin post");
  expect_error(c->Delete("/api/jobs/0123456789abcdef", foreign), 403, "cross-origin delete");
}

TEST(ServeApi, QueueIsBoundedAndDeleteStopsTheProcessGroup) {
  const fs::path d = fresh_dir("queue");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  o.max_queued = 1;
  std::string a, b;
  const std::string png = png_bytes(120);
  {
    RunningServer s(o);
    auto c = s.client();
    auto r = post_job(*c, {{"image", png, "p.png", "image/png"}});
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201);
    a = json::parse(r->body)["id"];
    EXPECT_EQ(r->get_header_value("Location"), "/api/jobs/" + a);
    EXPECT_EQ(wait_for_job(*c, a, [](const json& j) { return j["status"] == "running"; }, 10)["status"], "running");
    r = post_job(*c, {{"image", png, "p.png", "image/png"}});
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201);
    b = json::parse(r->body)["id"];
    expect_error(post_job(*c, {{"image", png, "p.png", "image/png"}}), 429, "queue full");
    EXPECT_EQ(json::parse(c->Get("/api/jobs")->body).size(), 2u);

    // Wait for the grandchild, then delete the running job: the whole group goes.
    pid_t grandchild = 0;
    for (int i = 0; i < 100 && grandchild == 0; ++i) {
      std::ifstream(d / "pids") >> grandchild;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GT(grandchild, 0);
    EXPECT_TRUE(process_alive(grandchild));
    const auto t0 = std::chrono::steady_clock::now();
    r = c->Delete("/api/jobs/" + a);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    for (int i = 0; i < 40 && process_alive(grandchild); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_FALSE(process_alive(grandchild));
    EXPECT_FALSE(fs::exists(d / "workspace" / "jobs" / a));
    expect_error(c->Get("/api/jobs/" + a), 404, "deleted job");
    // The waiting job runs next; the queue has room again.
    EXPECT_EQ(wait_for_job(*c, b, [](const json& j) { return j["status"] == "running"; }, 10)["status"], "running");
  }
  // The server stopped while b ran: b is queued again for the next start, and runs.
  EXPECT_EQ(json::parse(std::ifstream(d / "workspace" / "jobs" / b / "job.json"))["status"], "queued");
  RunningServer s2(o);
  auto c2 = s2.client();
  EXPECT_EQ(wait_for_job(*c2, b, [](const json& j) { return j["status"] == "running"; }, 10)["status"], "running");
}

TEST(ServeApi, ClientLeavingMidStreamDoesNotHurtTheServer) {
  const fs::path d = fresh_dir("disconnect");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  RunningServer s(o);
  auto c = s.client();
  const auto r = post_job(*c, {{"image", png_bytes(120), "p.png", "image/png"}});
  ASSERT_TRUE(r);
  const std::string id = json::parse(r->body)["id"];
  for (int k = 0; k < 5; ++k) {
    auto sc = s.client();
    std::string got;
    const auto er = sc->Get("/api/jobs/" + id + "/events", [&](const char* data, size_t n) {
      got.append(data, n);
      return false;  // hang up after the first chunk
    });
    EXPECT_FALSE(er);  // cancelled by us
    EXPECT_NE(got.find("event: job"), std::string::npos) << got;
  }
  // Also a raw socket that sends half a request and vanishes.
  {
    httplib::Client raw("127.0.0.1", s.port());
    raw.set_read_timeout(1, 0);
    raw.Post("/api/jobs", {{"Content-Length", "100000"}}, std::string(10, 'x'), "multipart/form-data; boundary=x");
  }
  const auto after = c->Get("/api/jobs/" + id);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
  EXPECT_EQ(json::parse(after->body)["status"], "running");
}

TEST(ServeApi, FailedJobShowsTheOneLineError) {
  const fs::path d = fresh_dir("failed");
  RunningServer s(options_in(d));
  auto c = s.client();
  // A flat picture: generate finds no garment.
  std::vector<unsigned char> buf;
  cv::imencode(".png", cv::Mat(96, 96, CV_8UC3, cv::Scalar(200, 200, 200)), buf);
  const auto r = post_job(*c, {{"image", std::string(buf.begin(), buf.end()), "flat.png", "image/png"},
                               {"template", "tshirt", "", ""}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::string id = json::parse(r->body)["id"];
  const json j = wait_for_job(*c, id, [](const json& x) { return x["status"] == "failed" || x["status"] == "done"; }, 60);
  ASSERT_EQ(j["status"], "failed") << j.dump();
  const std::string err = j["error"];
  EXPECT_FALSE(err.empty());
  EXPECT_EQ(err.find('\n'), std::string::npos);
  EXPECT_EQ(err.find(d.string()), std::string::npos) << "workspace paths are not shown: " << err;
  EXPECT_EQ(err.rfind("input/image.png: ", 0), 0u) << err;
}

TEST(ServeApi, GenerateJobStreamsProgressAndPersists) {
  const fs::path d = fresh_dir("generate");
  const gg::serve::ServeOptions o = options_in(d);
  std::string id;
  {
    RunningServer s(o);
    auto c = s.client();
    auto r = c->Get("/api/templates");
    ASSERT_TRUE(r);
    const json templates = json::parse(r->body);
    ASSERT_GE(templates.size(), 2u);
    EXPECT_EQ(templates[0]["name"], "auto");
    EXPECT_EQ(templates[1]["name"], "tshirt");
    r = c->Get(templates[1]["thumbnail"].get<std::string>());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->body.substr(1, 3), "PNG");

    r = post_job(*c, {{"image", png_bytes(200), "shirt.png", "image/png"},
                      {"template", "tshirt", "", ""},
                      // Enough iterations that the deformation outlasts the stream's start: the
                      // stream sends the job's state as it changes, not a replay of past states.
                      {"options", R"({"iterations": 60, "texture_size": 128, "body": "none"})", "", ""}});
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
    id = json::parse(r->body)["id"];

    // Server-sent events until the job ends: progress never goes back, stages in order.
    std::string buffer;
    std::vector<json> events;
    const auto er = c->Get("/api/jobs/" + id + "/events", [&](const char* data, size_t n) {
      buffer.append(data, n);
      for (std::size_t e; (e = buffer.find("\n\n")) != std::string::npos;) {
        const std::string ev = buffer.substr(0, e);
        buffer.erase(0, e + 2);
        const auto p = ev.find("data: ");
        if (ev.rfind("event: job", 0) == 0 && p != std::string::npos) events.push_back(json::parse(ev.substr(p + 6)));
      }
      return true;
    });
    ASSERT_TRUE(er) << httplib::to_string(er.error());
    ASSERT_FALSE(events.empty());
    const json last = events.back();
    ASSERT_EQ(last["status"], "done") << last.dump();
    EXPECT_DOUBLE_EQ(last["progress"].get<double>(), 1.0);
    double prev = 0.0;
    bool saw_deform = false;
    for (const json& e : events) {
      EXPECT_GE(e["progress"].get<double>(), prev - 1e-12);
      prev = e["progress"].get<double>();
      if (e["stage"] == "deform" && e["iteration"].get<int>() > 0) {
        saw_deform = true;
        EXPECT_TRUE(e["terms"].contains("cd")) << e.dump();
      }
    }
    EXPECT_TRUE(saw_deform);
    EXPECT_GE(last["previews"].get<int>(), 1);
    for (const char* f : {"garment.glb", "garment.obj", "garment.mtl", "texture.png", "report.json"}) {
      EXPECT_NE(std::find(last["files"].begin(), last["files"].end(), f), last["files"].end()) << f;
    }
    r = c->Get("/api/jobs/" + id + "/files/garment.glb");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->body.substr(0, 4), "glTF");
    EXPECT_EQ(r->get_header_value("Content-Type"), "model/gltf-binary");
    r = c->Get("/api/jobs/" + id + "/files/preview.png");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->body.substr(1, 3), "PNG");
    r = c->Get("/api/jobs/" + id + "/files/report.json");
    ASSERT_TRUE(r);
    EXPECT_EQ(json::parse(r->body)["template"], "tshirt");

    // Touch the cloth: a session, its frame stream (left mid-stream), grabs good and bad.
    r = c->Post("/api/jobs/" + id + "/cloth");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
    const json session = json::parse(r->body);
    const std::string sid = session["session"];
    const int n = session["vertices"];
    ASSERT_GT(n, 100);
    std::string bytes;
    auto sc = s.client();
    EXPECT_FALSE(sc->Get("/api/cloth/" + sid + "/frames", [&](const char* data, size_t len) {
      bytes.append(data, len);
      return bytes.size() < 3 * (16 + 12 * std::size_t(n));  // three frames, then hang up
    }));
    ASSERT_GE(bytes.size(), 3 * (16 + 12 * std::size_t(n)));
    std::uint32_t header[2];
    std::memcpy(header, bytes.data(), sizeof header);
    EXPECT_EQ(header[1], std::uint32_t(n));
    const std::string grab = "/api/cloth/" + sid + "/grab";
    expect_error(c->Post(grab, "not json", "application/json"), 400, "grab not JSON");
    expect_error(c->Post(grab, R"({"vertex": 1})", "application/json"), 400, "grab without target");
    expect_error(c->Post(grab, R"({"vertex": 1, "target": [0, "a", 0]})", "application/json"), 400, "grab bad target");
    expect_error(c->Post(grab, json{{"vertex", n}, {"target", {0, 0, 0}}}.dump(), "application/json"), 400,
                 "grab vertex out of range");
    r = c->Post(grab, R"({"vertex": 3, "target": [0.1, 0.2, 0.3]})", "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body;
    r = c->Get("/api/cloth/" + sid);
    ASSERT_TRUE(r);
    EXPECT_EQ(json::parse(r->body)["grabbed"], 3);
    r = c->Post("/api/cloth/" + sid + "/release");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    r = c->Delete("/api/cloth/" + sid);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    expect_error(c->Get("/api/cloth/" + sid), 404, "deleted session");
  }
  // A new server on the same workspace shows the finished job and its files.
  RunningServer s2(o);
  auto c2 = s2.client();
  const auto r = c2->Get("/api/jobs");
  ASSERT_TRUE(r);
  const json list = json::parse(r->body);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["id"], id);
  EXPECT_EQ(list[0]["status"], "done");
  const auto glb = c2->Get("/api/jobs/" + id + "/files/garment.glb");
  ASSERT_TRUE(glb);
  EXPECT_EQ(glb->status, 200);
  EXPECT_EQ(glb->body.substr(0, 4), "glTF");
}

// Probes a new user made that the tests above did not contain.
namespace {

// A raw connection that sends `request` and then only holds the socket open.
int open_raw(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  if (send(fd, request.data(), request.size(), 0) != static_cast<ssize_t>(request.size())) return -1;
  return fd;
}

// The status line's code of what the server answers on a raw connection (0: nothing in 10 s).
int raw_status(int fd) {
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  char buf[512];
  const ssize_t n = recv(fd, buf, sizeof buf - 1, 0);
  if (n <= 12) return 0;
  buf[n] = 0;
  return std::atoi(buf + 9);  // "HTTP/1.1 429 ..."
}

}  // namespace

TEST(ServeApiProbes, NamesThatAreNotUtf8AreRefusedNotAnInternalError) {
  const fs::path d = fresh_dir("utf8");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  RunningServer s(o);
  auto c = s.client();
  const auto r = post_job(*c, {{"image", png_bytes(120), "p.png", "image/png"}});
  ASSERT_TRUE(r);
  const std::string id = json::parse(r->body)["id"];
  // Overlong UTF-8 for "../" (a classic traversal spelling) and a lone continuation byte.
  expect_error(c->Get("/api/jobs/" + id + "/files/%c0%ae%c0%ae%2fjob.json"), 400, "overlong dots");
  expect_error(c->Get("/api/jobs/" + id + "/files/%80"), 400, "lone continuation byte");
  expect_error(c->Get("/static/%ff%fe"), 404, "page file not UTF-8");
  expect_error(c->Get("/api/templates/%c0%ae/thumbnail.png"), 404, "template not UTF-8");
  expect_error(c->Get("/api/jobs/%e2%80%ae"), 400, "job id not hex");
}

TEST(ServeApiProbes, RequestBodiesNeedAContentLength) {
  const fs::path d = fresh_dir("length");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  o.max_upload_bytes = 1 << 20;
  RunningServer s(o);
  // A chunked upload is refused before its body is read (it could not be held to the limit).
  int fd = open_raw(s.port(), "POST /api/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: multipart/form-data; "
                              "boundary=x\r\nTransfer-Encoding: chunked\r\n\r\n");
  ASSERT_GE(fd, 0);
  EXPECT_EQ(raw_status(fd), 411);
  close(fd);
  // A POST without a body length (curl -X POST) is told what to send.
  fd = open_raw(s.port(), "POST /api/jobs/0123456789abcdef/cloth HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  ASSERT_GE(fd, 0);
  EXPECT_EQ(raw_status(fd), 411);
  close(fd);
  // With a length over the limit: 413 once the body is sent.
  auto c = s.client();
  expect_error(post_job(*c, {{"image", std::string(2 << 20, 'x'), "big.png", "image/png"}}), 413, "too large");
}

TEST(ServeApiProbes, StreamsAreBoundedAndTheRestStaysAnswered) {
  const fs::path d = fresh_dir("streams");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  RunningServer s(o);
  auto c = s.client();
  const auto r = post_job(*c, {{"image", png_bytes(120), "p.png", "image/png"}});
  ASSERT_TRUE(r);
  const std::string id = json::parse(r->body)["id"];
  ASSERT_EQ(wait_for_job(*c, id, [](const json& j) { return j["status"] == "running"; }, 10)["status"], "running");
  // Open event streams that are never read, until the server says no.
  const std::string get = "GET /api/jobs/" + id + "/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  std::vector<int> fds;
  int refused = 0;
  for (int k = 0; k < 40 && refused == 0; ++k) {
    const int fd = open_raw(s.port(), get);
    ASSERT_GE(fd, 0);
    fds.push_back(fd);
    if (raw_status(fd) == 429) refused = k + 1;
  }
  EXPECT_GT(refused, 8) << "a few pages' worth of streams are allowed";
  EXPECT_LE(refused, 40) << "the streams are bounded";
  // The page's ordinary requests still get answers at once.
  const auto t0 = std::chrono::steady_clock::now();
  const auto list = c->Get("/api/jobs");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  for (int fd : fds) close(fd);
  // Closed streams are counted out (the pings notice within a second or two).
  bool again = false;
  for (int k = 0; k < 50 && !again; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const int fd = open_raw(s.port(), get);
    again = raw_status(fd) == 200;
    close(fd);
  }
  EXPECT_TRUE(again);
}

TEST(ServeApiProbes, GrabsAreCheckedExactly) {
  const gg::TriMesh shirt = gg::builtin_template("tank-top");
  const fs::path d = fresh_dir("grab");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  // A done job made by hand: its garment is what generate writes (out/garment.obj, .glb).
  const std::string id = "00000000000000aa";
  const fs::path job = o.workspace / "jobs" / id;
  fs::create_directories(job / "out");
  fs::create_directories(job / "input");
  gg::write_mesh(shirt, job / "out" / "garment.obj");
  std::ofstream(job / "out" / "garment.glb") << "glTF";
  std::ofstream(job / "input" / "image.png") << png_bytes(64);
  std::ofstream(job / "job.json") << json{{"status", "done"}, {"image_file", "input/image.png"}, {"created", 1.0}}.dump();
  RunningServer s(o);
  auto c = s.client();
  auto r = c->Post("/api/jobs/" + id + "/cloth", "", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const json session = json::parse(r->body);
  const std::string grab = "/api/cloth/" + session["session"].get<std::string>() + "/grab";
  const int n = session["vertices"];
  expect_error(c->Post(grab, R"({"vertex": 4294967299, "target": [0, 0, 0]})", "application/json"), 400, "2^32 + 3");
  expect_error(c->Post(grab, R"({"vertex": -4294967296, "target": [0, 0, 0]})", "application/json"), 400, "-2^32");
  expect_error(c->Post(grab, R"({"vertex": 18446744073709551615, "target": [0, 0, 0]})", "application/json"), 400, "2^64 - 1");
  expect_error(c->Post(grab, R"({"vertex": 1, "target": [0, 0, 0], "pin": true})", "application/json"), 400, "unknown key");
  expect_error(c->Post(grab, R"({"vertex": 1, "target": [1e400, 0, 0]})", "application/json"), 400, "not finite");
  r = c->Post(grab, json{{"vertex", n - 1}, {"target", {0.0, 0.5, 0.1}}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(json::parse(r->body)["grabbed"], n - 1);
}

TEST(ServeApiProbes, ARestartStopsTheGenerateACrashedServerLeftRunning) {
  const fs::path d = fresh_dir("crash");
  gg::serve::ServeOptions o = options_in(d);
  o.garmentgen = sleepy_program(d);
  // What a server killed with SIGKILL leaves: job.json "running" with the child's pid, and the
  // child (in its own process group) still running in the job's folder. And an unrelated process
  // whose pid a second such job names: it must be left alone.
  auto start = [](const std::vector<std::string>& argv) {
    const pid_t pid = fork();
    if (pid == 0) {
      setpgid(0, 0);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    setpgid(pid, pid);
    return pid;
  };
  const std::string a = "00000000000000a1", b = "00000000000000b2";
  for (const std::string& id : {a, b}) fs::create_directories(o.workspace / "jobs" / id / "input");
  const pid_t left = start({"sh", "-c", "sleep 60", (o.workspace / "jobs" / a / "input/image.png").string()});
  const pid_t other = start({"sleep", "60"});
  auto write_job = [&](const std::string& id, pid_t pid) {
    std::ofstream(o.workspace / "jobs" / id / "input" / "image.png") << png_bytes(64);
    std::ofstream(o.workspace / "jobs" / id / "job.json")
        << json{{"status", "running"}, {"image_file", "input/image.png"}, {"created", 1.0}, {"pid", pid}}.dump();
  };
  write_job(a, left);
  write_job(b, other);
  ASSERT_TRUE(process_alive(left));
  {
    RunningServer s(o);
    int status = 0;
    EXPECT_EQ(waitpid(left, &status, 0), left);  // the leftover was killed
    EXPECT_TRUE(WIFSIGNALED(status));
    EXPECT_TRUE(process_alive(other)) << "a process that is not the job's is left alone";
    auto c = s.client();
    EXPECT_EQ(wait_for_job(*c, a, [](const json& j) { return j["status"] == "running"; }, 10)["status"], "running");
  }
  kill(other, SIGKILL);
  waitpid(other, nullptr, 0);
}
