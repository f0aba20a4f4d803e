// All-or-nothing output directories: staging beside DIR, manifest-based replacement, locks,
// recovery from killed runs and cleanup on signals.
#include <signal.h>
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

#include "gg/core/errors.h"
#include "gg/core/staging_dir.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_staging_" + name);
}

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string get(const fs::path& p) { return gg::test::read_file(p); }
using gg::test::snapshot;

// Names in `dir` that garmentgen puts beside an output (staging, backups, locks).
std::vector<std::string> hidden_beside(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (!n.empty() && n[0] == '.') v.push_back(n);
  }
  return v;
}

void publish_set(const fs::path& out, const std::map<std::string, std::string>& files) {
  gg::StagingDir stage(out);
  for (const auto& [f, text] : files) put(stage.path() / f, text);
  stage.publish();
}

}  // namespace

TEST(StagingDir, StagesBesideDirEvenWithATrailingSlashAndPublishesByRename) {
  const fs::path root = fresh_dir("fresh");
  const fs::path out = root / "result";
  {
    gg::StagingDir stage(out.string() + "/");
    EXPECT_EQ(stage.path().parent_path(), root);
    EXPECT_EQ(stage.out(), out);
    EXPECT_FALSE(fs::exists(out));  // nothing appears in DIR before publish
    put(stage.path() / "garment.obj", "v 0 0 0\n");
    put(stage.path() / "renders" / "front.png", "png");
    EXPECT_TRUE(fs::exists(root / ".result.lock"));
    stage.publish();
  }
  const auto s = snapshot(out);
  EXPECT_EQ(s.at("garment.obj"), "v 0 0 0\n");
  EXPECT_EQ(s.at("renders/front.png"), "png");
  EXPECT_TRUE(s.count(".garmentgen-manifest.json"));
  EXPECT_TRUE(hidden_beside(root).empty()) << hidden_beside(root).front();
}

TEST(StagingDir, AnUnpublishedRunLeavesTheEarlierResultIntact) {
  const fs::path root = fresh_dir("unpublished");
  const fs::path out = root / "result";
  publish_set(out, {{"a.txt", "old a"}, {"renders/r.png", "old r"}});
  const auto before = snapshot(out);
  {
    gg::StagingDir stage(out);
    put(stage.path() / "a.txt", "new a");
    // no publish: a failed run
  }
  EXPECT_EQ(snapshot(out), before);
  EXPECT_TRUE(hidden_beside(root).empty());
}

TEST(StagingDir, ReplacesOnlyItsOwnOutputsAndKeepsTheUsersFiles) {
  const fs::path root = fresh_dir("own");
  const fs::path out = root / "result";
  publish_set(out, {{"a.txt", "old a"}, {"renders/x.png", "old x"}, {"renders/y.png", "old y"},
                    {"painter/v0.png", "old v"}});
  put(out / "renders" / "mine.png", "the user's");
  put(out / "notes.txt", "notes");
  publish_set(out, {{"a.txt", "new a"}, {"renders/x.png", "new x"}});
  const auto s = snapshot(out);
  EXPECT_EQ(s.at("a.txt"), "new a");
  EXPECT_EQ(s.at("renders/x.png"), "new x");
  EXPECT_FALSE(s.count("renders/y.png"));          // an earlier output this run did not write
  EXPECT_FALSE(fs::exists(out / "painter"));        // its folder held only earlier outputs
  EXPECT_EQ(s.at("renders/mine.png"), "the user's");
  EXPECT_EQ(s.at("notes.txt"), "notes");
  EXPECT_TRUE(hidden_beside(root).empty());
}

TEST(StagingDir, RefusesADirectoryThatIsNotAGarmentgenResult) {
  const fs::path root = fresh_dir("foreign");
  const fs::path out = root / "photos";
  put(out / "holiday.jpg", "jpeg");
  try {
    gg::StagingDir stage(out);
    FAIL() << "accepted a foreign directory";
  } catch (const gg::InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("photos: holds files that garmentgen did not write"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(get(out / "holiday.jpg"), "jpeg");
  EXPECT_TRUE(hidden_beside(root).empty());
  // A file where DIR should be, and "." are refused; an empty directory is fine.
  put(root / "file", "x");
  EXPECT_THROW(gg::StagingDir(root / "file"), gg::InvalidInputError);
  EXPECT_EQ(get(root / "file"), "x");
  EXPECT_THROW(gg::StagingDir("."), gg::InvalidInputError);
  EXPECT_THROW(gg::StagingDir(""), gg::InvalidInputError);
  fs::create_directory(root / "empty");
  publish_set(root / "empty", {{"a.txt", "a"}});
  EXPECT_EQ(get(root / "empty" / "a.txt"), "a");
}

TEST(StagingDir, NeverReplacesAFileTheUserPutWhereAnOutputGoes) {
  const fs::path root = fresh_dir("collide");
  const fs::path out = root / "result";
  publish_set(out, {{"a.txt", "old a"}});
  put(out / "b.txt", "the user's b");
  put(out / "renders", "a file named like an output folder");
  const auto before = snapshot(out);
  for (const std::string& clash : {std::string("b.txt"), std::string("renders/v.png")}) {
    gg::StagingDir stage(out);
    put(stage.path() / "a.txt", "new a");
    put(stage.path() / clash, "new");
    try {
      stage.publish();
      FAIL() << "replaced " << clash;
    } catch (const gg::InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find("was not written by garmentgen"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find(".partial-"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(snapshot(out), before);
}

TEST(StagingDir, ASecondRunIntoTheSameDirRefusesOrWaits) {
  const fs::path root = fresh_dir("lock");
  const fs::path out = root / "result";
  auto first = std::make_unique<gg::StagingDir>(out);
  try {
    gg::StagingDir second(out);
    FAIL() << "two runs hold the same output";
  } catch (const gg::InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("another garmentgen run (pid " + std::to_string(getpid()) + ")"),
              std::string::npos)
        << e.what();
  }
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    first.reset();
  });
  gg::StagingDir waited(out, {.lock_wait_s = 10.0});
  release.join();
  put(waited.path() / "a.txt", "a");
  waited.publish();
  EXPECT_EQ(get(out / "a.txt"), "a");
}

TEST(StagingDir, RemovesStagingLeftByARunThatDied) {
  const fs::path root = fresh_dir("stale");
  const fs::path out = root / "result";
  put(root / ".result.partial-999999" / "garment.obj", "half");
  put(root / ".other.partial-999999" / "x", "another output's staging: not ours to touch");
  put(root / ".result.partial-notapid" / "x", "not a staging name");
  {
    gg::StagingDir stage(out);
    EXPECT_FALSE(fs::exists(root / ".result.partial-999999"));
  }
  EXPECT_TRUE(fs::exists(root / ".other.partial-999999" / "x"));
  EXPECT_TRUE(fs::exists(root / ".result.partial-notapid" / "x"));
}

TEST(StagingDir, APublishCutShortBySigkillIsRolledBackByTheNextRun) {
  const fs::path root = fresh_dir("rollback");
  const fs::path out = root / "result";
  publish_set(out, {{"a.txt", "old a"}, {"sub/b.txt", "old b"}});
  put(out / "user.txt", "the user's");
  const auto before = snapshot(out);
  // The state a publish leaves when killed half-way: old manifest and old files moved aside, one
  // new file moved in, the rest (and the new manifest) still staged.
  const fs::path backup = root / ".result.previous-4242", staged = root / ".result.partial-4242";
  fs::create_directories(backup / "sub");
  fs::rename(out / ".garmentgen-manifest.json", backup / ".garmentgen-manifest.json");
  fs::rename(out / "a.txt", backup / "a.txt");
  fs::rename(out / "sub" / "b.txt", backup / "sub" / "b.txt");
  put(out / "a.txt", "new a");
  put(staged / "c.txt", "new c");
  put(staged / ".garmentgen-manifest.json", R"({"garmentgen": "0", "files": ["a.txt", "c.txt"]})");
  { gg::StagingDir next(out); }
  EXPECT_EQ(snapshot(out), before);
  EXPECT_TRUE(hidden_beside(root).empty());

  // Killed after the new manifest arrived: the publish was complete, only the backup remains.
  publish_set(out, {{"a.txt", "newer a"}});
  const auto after = snapshot(out);
  put(root / ".result.previous-4243" / "a.txt", "old a");
  { gg::StagingDir next(out); }
  EXPECT_EQ(snapshot(out), after);
  EXPECT_TRUE(hidden_beside(root).empty());
}

TEST(StagingDir, ErrorsNameTheOutputDirectoryNotTheStagingFolder) {
  const fs::path root = fresh_dir("message");
  gg::StagingDir stage(root / "result");
  try {
    stage.run([&] { throw gg::IoError((stage.path() / "garment.obj").string() + ": cannot write file"); });
    FAIL();
  } catch (const gg::IoError& e) {
    EXPECT_EQ(std::string(e.what()), (root / "result" / "garment.obj").string() + ": cannot write file");
  }
  EXPECT_EQ(stage.run([] { return 7; }), 7);
}

// SIGINT/SIGTERM while a run writes: the staging folder and the lock go, the earlier result stays,
// and the process still ends by that signal.
TEST(StagingDir, ASignalRemovesTheStagingFolderAndReRaises) {
  for (const int sig : {SIGINT, SIGTERM}) {
    const fs::path root = fresh_dir("signal" + std::to_string(sig));
    const fs::path out = root / "result";
    publish_set(out, {{"a.txt", "old a"}});
    const auto before = snapshot(out);
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      gg::StagingDir stage(out);
      for (int i = 0; i < 50; ++i) put(stage.path() / "renders" / ("v" + std::to_string(i) + ".png"), "x");
      (void)!write(ready[1], "k", 1);
      for (;;) pause();
    }
    char c;
    ASSERT_EQ(read(ready[0], &c, 1), 1);
    ASSERT_FALSE(hidden_beside(root).empty());  // staging and lock exist while it runs
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_TRUE(hidden_beside(root).empty()) << hidden_beside(root).front();
    EXPECT_EQ(snapshot(out), before);
    close(ready[0]);
    close(ready[1]);
  }
}

// A publish that fails half-way (a read-only folder of the earlier result) rolls back. Permissions
// do not bind root, so as root the scenario runs in a child that drops to an unprivileged user.
TEST(StagingDir, APublishThatFailsHalfWayLeavesTheEarlierResultByteForByte) {
  const fs::path root = fresh_dir("readonly");
  if (getuid() == 0) fs::permissions(root, fs::perms::all);  // the unprivileged child writes here
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (getuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(10);
    const fs::path out = root / "result";
    int rc = 0;
    try {
      publish_set(out, {{"a.txt", "old a"}, {"renders/r.png", "old r"}, {"z.txt", "old z"}});
      fs::permissions(out / "renders", fs::perms::owner_read | fs::perms::owner_exec);
      const auto before = snapshot(out);
      try {
        publish_set(out, {{"a.txt", "new a"}, {"renders/r.png", "new r"}, {"z.txt", "new z"}});
        rc = 11;  // published through a read-only folder
      } catch (const gg::IoError& e) {
        if (std::string(e.what()).find("the earlier result is unchanged") == std::string::npos) rc = 12;
        if (std::string(e.what()).find(".partial-") != std::string::npos) rc = 13;
      }
      if (rc == 0 && snapshot(out) != before) rc = 14;
      if (rc == 0 && !hidden_beside(root).empty()) rc = 15;
      fs::permissions(out / "renders", fs::perms::owner_all);
    } catch (...) {
      rc = 16;
    }
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setuid, 11 published, 12/13 message, 14 changed, 15 leftovers";
  fs::remove_all(root);
}
