// The studio's JSON API over real HTTP (cpp-httplib's client): every error path of docs/SERVE.md,
// the job queue with a stand-in program, cancellation, persistence across restarts, server-sent
// events, and a client that goes away mid-stream.
#include <signal.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "gg/pipeline/example_image.h"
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
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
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
                      {"options", R"({"iterations": 12, "texture_size": 128})", "", ""}});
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
