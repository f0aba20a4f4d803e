// The CLI as an attacker or an unlucky user meets it: interrupted runs, hanging child programs,
// concurrent runs, files garmentgen did not write, bad numbers, corrupt inputs, unreadable
// files. Every failure is exactly one line "garmentgen: error: ..." on stderr.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/cli_runner.h"
#include "gg/io/obj.h"
#include "gg/mesh/primitives.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_cli_hard_" + name);
}

using gg::test::snapshot;
std::string slurp(const fs::path& p) { return gg::test::read_file(p); }

// Entries of `dir` starting with '.' (garmentgen's staging folders, backups and locks).
std::vector<std::string> hidden(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string()[0] == '.') v.push_back(e.path().filename().string());
  return v;
}

struct CliRun {
  int code = -1;    // exit status, or -1 when ended by a signal
  int signal = 0;
  std::string err;  // stderr only
};

// garmentgen with stderr captured on its own, stdout discarded; `prefix` runs it through another
// program (e.g. setpriv). Guarded by `timeout` so that a hang fails the test instead of blocking.
CliRun run(const std::string& args, const std::string& prefix = "") {
  const fs::path err = gg::test::unique_temp_path("gg_cli_hard_err");
  const std::string cmd = "timeout -s KILL 120 " + prefix + " " + GG_CLI_PATH + " " + args + " >/dev/null 2>" + err.string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.err = slurp(err);
  fs::remove(err);
  return r;
}

// One line, in the documented form.
void expect_one_error_line(const CliRun& r, const std::string& text) {
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("garmentgen: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(text), std::string::npos) << "expected '" << text << "' in: " << r.err;
  EXPECT_EQ(r.err.find(".partial-"), std::string::npos) << "a staging path was quoted: " << r.err;
}

// garmentgen started in the background (stdout/stderr to files), for sending it signals.
struct Background {
  pid_t pid = -1;
  int status = 0;
  explicit Background(const std::string& args, const fs::path& err) {
    pid = fork();
    if (pid == 0) {
      const std::string cmd = std::string("exec ") + GG_CLI_PATH + " " + args + " >/dev/null 2>" + err.string();
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  void wait() { waitpid(pid, &status, 0); }
};

bool alive(pid_t pid) {
  if (kill(pid, 0) != 0) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string a, b, state;
  stat >> a >> b >> state;
  return state != "Z";
}

template <class Pred>
bool wait_for(Pred p, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return p();
}

// A small template and guide, and a config for fast runs.
struct DeformFixture {
  fs::path d, templ, guide, config;
  explicit DeformFixture(const std::string& name) : d(temp_dir(name)) {
    templ = d / "tube.obj";
    guide = d / "guide.obj";
    config = d / "fast.json";
    gg::write_obj(gg::make_tube(0.3, 1.0, 16, 6), templ);
    gg::write_obj(gg::make_loft({{-0.5, 0.3, 0.3}, {0.0, 0.5, 0.4}, {0.5, 0.3, 0.3}}, 24, 3), guide);
    std::ofstream(config) << R"({"mesh_samples": 300, "guide_samples": 300, "views": 1, "view_size": 32})";
  }
  std::string args(const fs::path& out, int iterations = 5) const {
    return "deform --quiet --template " + templ.string() + " --guide " + guide.string() + " --config " +
           config.string() + " --iterations " + std::to_string(iterations) + " --out " + out.string();
  }
  ~DeformFixture() { fs::remove_all(d); }
};

// A real program that hangs: it starts a descendant, writes both pids and waits forever.
fs::path write_hanging_program(const fs::path& dir) {
  const fs::path p = dir / "hang.sh";
  std::ofstream(p) << "#!/bin/sh\nsleep 1000 &\necho $$ $! > \"$1\"\nwait\n";
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

std::pair<pid_t, pid_t> read_pids(const fs::path& p) {
  long a = 0, b = 0;
  std::ifstream(p) >> a >> b;
  return {pid_t(a), pid_t(b)};
}

}  // namespace

// Item 2: a user's files in --out are never deleted; a foreign non-empty --out is refused.
TEST(CliHardening, NeverDeletesOrOverwritesTheUsersFiles) {
  DeformFixture f("userfiles");
  const fs::path out = f.d / "result";
  ASSERT_EQ(run(f.args(out)).code, 0);
  std::ofstream(out / "renders" / "mine.png") << "the user's picture";
  std::ofstream(out / "notes.txt") << "the user's notes";
  const CliRun again = run(f.args(out.string() + "/"));  // trailing slash: same directory
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(slurp(out / "renders" / "mine.png"), "the user's picture");
  EXPECT_EQ(slurp(out / "notes.txt"), "the user's notes");
  EXPECT_TRUE(fs::exists(out / "garment.obj"));
  EXPECT_TRUE(hidden(f.d).empty()) << hidden(f.d).front();
  for (const auto& e : fs::directory_iterator(out)) EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos);

  const fs::path photos = f.d / "photos";
  fs::create_directories(photos);
  std::ofstream(photos / "holiday.jpg") << "jpeg";
  const CliRun foreign = run(f.args(photos));
  EXPECT_EQ(foreign.code, 3);
  expect_one_error_line(foreign, "photos: holds files that garmentgen did not write");
  EXPECT_EQ(slurp(photos / "holiday.jpg"), "jpeg");
}

// Items 3 and 4: SIGINT/SIGTERM during a run with a hanging guide program: the program and its
// descendant are killed, the staging folder is removed, the earlier result is intact.
TEST(CliHardening, AnInterruptedRunKillsItsChildrenAndLeavesTheEarlierResult) {
  DeformFixture f("interrupt");
  const fs::path out = f.d / "result";
  ASSERT_EQ(run(f.args(out)).code, 0);
  const auto before = snapshot(out);
  const fs::path hang = write_hanging_program(f.d);
  cv::Mat photo(200, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(photo, cv::Rect(40, 30, 80, 140), cv::Scalar(40, 60, 200), cv::FILLED);
  cv::imwrite((f.d / "photo.png").string(), photo);
  for (const int sig : {SIGINT, SIGTERM}) {
    const fs::path pids = f.d / ("pids" + std::to_string(sig));
    Background g("generate --quiet --image " + (f.d / "photo.png").string() + " --template tshirt --guide-cmd \"" +
                     hang.string() + " " + pids.string() + "\" --out " + out.string(),
                 f.d / "err.txt");
    ASSERT_TRUE(wait_for([&] { return read_pids(pids).second > 0; }, 60)) << slurp(f.d / "err.txt");
    const auto [child, grandchild] = read_pids(pids);
    EXPECT_FALSE(hidden(f.d).empty());  // it is staging now
    kill(g.pid, sig);
    g.wait();
    EXPECT_TRUE(WIFSIGNALED(g.status) && WTERMSIG(g.status) == sig) << g.status;
    EXPECT_TRUE(wait_for([&] { return !alive(child) && !alive(grandchild); }, 5)) << "the guide program outlived garmentgen";
    EXPECT_TRUE(hidden(f.d).empty()) << hidden(f.d).front();
    EXPECT_EQ(snapshot(out), before);
  }
}

// Item 3: SIGKILL cannot be caught; the next run into the same --out removes what it left.
TEST(CliHardening, StagingLeftBySigkillIsRemovedByTheNextRun) {
  DeformFixture f("sigkill");
  const fs::path out = f.d / "result";
  ASSERT_EQ(run(f.args(out)).code, 0);
  const auto before = snapshot(out);
  Background g(f.args(out, 100000), f.d / "err.txt");
  ASSERT_TRUE(wait_for([&] {
    for (const auto& n : hidden(f.d)) if (n.find(".partial-") != std::string::npos) return true;
    return false;
  }, 60));
  kill(g.pid, SIGKILL);
  g.wait();
  EXPECT_FALSE(hidden(f.d).empty());
  EXPECT_EQ(snapshot(out), before);
  ASSERT_EQ(run(f.args(out)).code, 0);
  EXPECT_TRUE(hidden(f.d).empty()) << hidden(f.d).front();
}

// Item 8: a second run into the same --out refuses while the first holds the lock.
TEST(CliHardening, ASecondRunIntoTheSameOutRefuses) {
  DeformFixture f("lock");
  const fs::path out = f.d / "result";
  Background first(f.args(out, 100000), f.d / "err.txt");
  ASSERT_TRUE(wait_for([&] { return fs::exists(f.d / ".result.lock"); }, 60));
  const CliRun second = run(f.args(out));
  EXPECT_EQ(second.code, 3);
  expect_one_error_line(second, "result: another garmentgen run (pid " + std::to_string(first.pid) + ")");
  kill(first.pid, SIGTERM);
  first.wait();
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run(f.args(out)).code, 0);
}

// Item 4: the guide's and the painter's time-outs end the whole group; a signal name is reported.
TEST(CliHardening, HangingOrCrashingChildProgramsAreOneLineErrors) {
  DeformFixture f("children");
  const fs::path hang = write_hanging_program(f.d);
  cv::Mat photo(200, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(photo, cv::Rect(40, 30, 80, 140), cv::Scalar(40, 60, 200), cv::FILLED);
  cv::imwrite((f.d / "photo.png").string(), photo);
  const fs::path pids = f.d / "pids";
  const CliRun t = run("generate --quiet --image " + (f.d / "photo.png").string() + " --guide-timeout 1 --guide-cmd \"" +
                    hang.string() + " " + pids.string() + "\" --out " + (f.d / "o1").string());
  EXPECT_EQ(t.code, 3);
  expect_one_error_line(t, "--guide-cmd: '" + hang.string() + "' timed out after 1 s");
  const auto [child, grandchild] = read_pids(pids);
  EXPECT_TRUE(wait_for([&] { return !alive(child) && !alive(grandchild); }, 5));
  EXPECT_FALSE(fs::exists(f.d / "o1"));

  const CliRun s = run("generate --quiet --image " + (f.d / "photo.png").string() +
                    " --guide-cmd \"sh -c 'kill -SEGV \\$\\$'\" --out " + (f.d / "o2").string());
  EXPECT_EQ(s.code, 3);
  expect_one_error_line(s, "--guide-cmd: 'sh' was killed by SIGSEGV");

  ASSERT_EQ(run("shape tshirt --edge-length 0.08 --out " + (f.d / "tshirt.obj").string()).code, 0);
  fs::remove(pids);
  const CliRun p = run("texture --quiet --mesh " + (f.d / "tshirt.obj").string() + " --image " +
                    (f.d / "photo.png").string() + " --texture-size 64 --max-views 1 --no-mirrored-back --painter-timeout 1 --painter-cmd \"" +
                    hang.string() + " " + pids.string() + " {out}\" --out " + (f.d / "o3").string());
  EXPECT_EQ(p.code, 3);
  expect_one_error_line(p, "--painter-cmd: '" + hang.string() + "' timed out after 1 s");
  EXPECT_FALSE(fs::exists(f.d / "o3"));
  EXPECT_TRUE(hidden(f.d).empty()) << hidden(f.d).front();
}

// Item 5: impossible option values are usage errors (exit 2, one line) found before any work:
// the input image does not even exist, yet the option is what is reported.
TEST(CliHardening, BadNumbersAndOptionsAreUsageErrorsBeforeAnyWork) {
  const fs::path d = temp_dir("usage");
  const std::string gen = "generate --image " + (d / "missing.png").string() + " --out " + (d / "o").string() + " ";
  const std::string tex = "texture --mesh " + (d / "m.obj").string() + " --image " + (d / "missing.png").string() +
                          " --out " + (d / "o").string() + " ";
  for (const auto& [args, text] : std::vector<std::pair<std::string, std::string>>{
           {gen + "--iterations -3", "--iterations"},
           {gen + "--iterations 2.5", "--iterations"},
           {gen + "--seed -1", "--seed"},
           {gen + "--texture-size 8", "--texture-size"},
           {gen + "--texture-size 9000", "--texture-size"},
           {tex + "--texture-size 0", "--texture-size"},
           {tex + "--texture-size 9000", "--texture-size"},
           {gen + "--guide-timeout nan", "--guide-timeout"},
           {gen + "--guide-timeout inf", "--guide-timeout"},
           {gen + "--guide-timeout 0", "--guide-timeout"},
           {gen + "--guide-timeout -5", "--guide-timeout"},
           {gen + "--painter-timeout 0", "--painter-timeout"},
           {tex + "--painter-timeout nan", "--painter-timeout"},
           {gen + "--guide-thickness -1", "--guide-thickness"},
           {gen + "--guide-thickness 0", "--guide-thickness"},
           {gen + "--weight bogus=1", "unknown loss weight 'bogus'"},
           {gen + "--weight cd=nan", "--weight"},
           {gen + "--painter-cmd \"paint {nope} {out}\"", "unknown placeholder '{nope}'"},
           {tex + "--painter-cmd \"paint {nope} {out}\"", "unknown placeholder '{nope}'"},
           {gen + "--guide-cmd \"tool {nope}\"", "unknown placeholder '{nope}'"},
           {"generate --image x.png --out \"\"", "--out"},
           {"deform --template a.obj --guide b.obj --out \"\"", "--out"},
           {gen + "--no-such-option", "no-such-option"},
       }) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    expect_one_error_line(r, text);
  }
  EXPECT_FALSE(fs::exists(d / "o"));
  EXPECT_TRUE(hidden(d).empty());
  fs::remove_all(d);
}

// Item 5: a missing --back-image is found before the (slow) pipeline starts, and before --out is
// even looked at.
TEST(CliHardening, AMissingBackImageIsReportedFirst) {
  const fs::path d = temp_dir("back");
  cv::imwrite((d / "photo.png").string(), cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 0, 200)));
  fs::create_directories(d / "foreign");
  std::ofstream(d / "foreign" / "x.txt") << "x";
  const CliRun r = run("generate --image " + (d / "photo.png").string() + " --back-image " + (d / "nope.jpg").string() +
                    " --out " + (d / "foreign").string());
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r, (d / "nope.jpg").string() + ": no such file");
  fs::remove_all(d);
}

// Items 5 and 6: strict configs, a run whose optimisation fails numerically, a template without
// UVs asked for a texture, corrupt images, and index overflow: exit 3, one line, no output.
TEST(CliHardening, CorruptInputsAndFailedRunsDoNotExitZero) {
  DeformFixture f("corrupt");
  std::ofstream(f.d / "frac.json") << R"({"iterations": 2.5})";
  std::ofstream(f.d / "dup.json") << R"({"iterations": 4, "iterations": 5})";
  std::ofstream(f.d / "seed.json") << R"({"seed": -1})";
  for (const auto& [cfg, text] : std::vector<std::pair<std::string, std::string>>{
           {"frac.json", "'iterations' must be an integer"},
           {"dup.json", "key 'iterations' appears twice"},
           {"seed.json", "'seed' must be an integer"}}) {
    const CliRun r = run("deform --template " + f.templ.string() + " --guide " + f.guide.string() + " --config " +
                      (f.d / cfg).string() + " --out " + (f.d / "o").string());
    EXPECT_EQ(r.code, 3) << r.err;
    expect_one_error_line(r, (f.d / cfg).string() + ": " + text);
  }
  std::ofstream(f.d / "explode.json") << R"({"mesh_samples": 300, "guide_samples": 300, "views": 1, "view_size": 32,
                                             "learning_rate": 1e300, "max_rollbacks": 0})";
  const CliRun nan = run("deform --quiet --template " + f.templ.string() + " --guide " + f.guide.string() +
                      " --iterations 5 --config " + (f.d / "explode.json").string() + " --out " + (f.d / "o").string());
  EXPECT_EQ(nan.code, 3) << nan.err;
  expect_one_error_line(nan, f.templ.string() + ": the deformation failed numerically");
  EXPECT_FALSE(fs::exists(f.d / "o"));

  // A template without UVs, asked for a texture.
  gg::TriMesh bare = gg::make_tube(0.3, 1.0, 16, 6);
  bare.UV.resize(0, 2);
  bare.FUV.resize(0, 3);
  gg::write_obj(bare, f.d / "bare.obj");
  cv::Mat photo(200, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(photo, cv::Rect(40, 30, 80, 140), cv::Scalar(40, 60, 200), cv::FILLED);
  cv::imwrite((f.d / "photo.png").string(), photo);
  const CliRun nouv = run("generate --image " + (f.d / "photo.png").string() + " --template " + (f.d / "bare.obj").string() +
                       " --texture-size 256 --quiet --out " + (f.d / "o").string());
  EXPECT_EQ(nouv.code, 3);
  expect_one_error_line(nouv, "bare.obj: the template has no UVs, so no texture can be made");

  // A truncated JPEG.
  std::vector<unsigned char> jpg;
  cv::Mat noise(200, 160, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::imencode(".jpg", noise, jpg);
  std::ofstream(f.d / "cut.jpg", std::ios::binary).write(reinterpret_cast<const char*>(jpg.data()), std::streamsize(jpg.size() / 2));
  const CliRun cut = run("generate --image " + (f.d / "cut.jpg").string() + " --out " + (f.d / "o").string());
  EXPECT_EQ(cut.code, 3);
  expect_one_error_line(cut, (f.d / "cut.jpg").string() + ": corrupt JPEG");

  std::ofstream(f.d / "big.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967299\n";
  const CliRun big = run("inspect " + (f.d / "big.obj").string());
  EXPECT_EQ(big.code, 3);
  expect_one_error_line(big, "big.obj: line 4: index '4294967299' is out of range");
  EXPECT_FALSE(fs::exists(f.d / "o"));
}

// Items 6 and 7: a FIFO or a device as a mesh does not hang; "is a directory" and "permission
// denied" are said truthfully; mesh-level errors name the file.
TEST(CliHardening, FilesThatAreNotMeshesGetTruthfulOneLineErrors) {
  const fs::path d = temp_dir("files");
  ASSERT_EQ(mkfifo((d / "pipe.obj").c_str(), 0644), 0);
  fs::create_symlink("/dev/zero", d / "zero.ply");
  fs::create_directory(d / "folder.obj");
  std::ofstream(d / "flat.obj") << "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n";
  std::ofstream(d / "point.obj") << "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n";
  for (const auto& [file, text] : std::vector<std::pair<std::string, std::string>>{
           {"pipe.obj", "pipe.obj: not a regular file"},
           {"zero.ply", "zero.ply: not a regular file"},
           {"folder.obj", "folder.obj: is a directory"}}) {
    const CliRun r = run("inspect " + (d / file).string());
    EXPECT_EQ(r.code, 3) << file << ": " << r.err;
    expect_one_error_line(r, text);
  }
  for (const auto& [file, text] : std::vector<std::pair<std::string, std::string>>{
           {"flat.obj", "flat.obj: every face has zero area"}, {"point.obj", "point.obj: the mesh has zero extent"}}) {
    const CliRun r = run("deform --template " + (d / file).string() + " --guide " + (d / file).string() + " --out " +
                      (d / "o").string());
    EXPECT_EQ(r.code, 3) << file << ": " << r.err;
    expect_one_error_line(r, text);
  }
  // Permission denied, as a user permissions bind (root is dropped to nobody for this).
  std::ofstream(d / "secret.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  fs::permissions(d / "secret.obj", fs::perms::none);
  fs::create_directories(d / "ro");
  fs::permissions(d / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(d, fs::perms::all);
  const std::string as_user = getuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups" : "";
  const CliRun denied = run("inspect " + (d / "secret.obj").string(), as_user);
  EXPECT_EQ(denied.code, 3) << denied.err;
  expect_one_error_line(denied, "secret.obj: cannot open file (permission denied)");
  const CliRun ro = run("shape tshirt --out " + (d / "ro" / "t.obj").string(), as_user);
  EXPECT_EQ(ro.code, 3) << ro.err;
  EXPECT_NE(ro.err.find("ermission denied"), std::string::npos) << ro.err;
  fs::permissions(d / "ro", fs::perms::all);
  fs::remove_all(d);
}

// Item 1 at the CLI: a crafted glTF is refused with one line.
TEST(CliHardening, CraftedGltfIsRefused) {
  const fs::path d = temp_dir("gltf");
  std::ofstream(d / "m.gltf") << R"({"asset": {"version": "2.0"}, "buffers": [{"uri": "/etc/passwd", "byteLength": 36}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]})";
  const CliRun r = run("inspect " + (d / "m.gltf").string());
  EXPECT_EQ(r.code, 3);
  expect_one_error_line(r, "m.gltf: buffer 0 refers to '/etc/passwd' (an absolute path)");
  fs::remove_all(d);
}
