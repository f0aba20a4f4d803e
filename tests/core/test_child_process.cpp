#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/process.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;
using namespace gg;

namespace {

fs::path fresh(const std::string& name) {
  return gg::test::fresh_temp_dir("gg_child_" + name);
}

// True while the process exists and is not a zombie.
bool alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  if (!std::getline(stat, s)) return false;
  const auto close = s.rfind(')');
  return close != std::string::npos && close + 2 < s.size() && s[close + 2] != 'Z';
}

bool ends_within(pid_t pid, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (!alive(pid)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

TEST(ChildProcess, RunsInItsFolderWithItsEnvironmentAndFiles) {
  const fs::path d = fresh("files");
  SpawnOptions o;
  o.cwd = d;
  o.stdout_path = d / "out.txt";
  o.stderr_path = d / "err.txt";
  o.env = {{"GG_TEST_VALUE", "forty two"}};
  ChildProcess c = ChildProcess::start({"sh", "-c", "pwd; echo \"$GG_TEST_VALUE\" >&2; exit 7"}, o);
  const ExitStatus s = c.wait();
  EXPECT_EQ(s.exit_code, 7);
  EXPECT_EQ(s.signal, 0);
  EXPECT_EQ(describe(s), "exit 7");
  EXPECT_EQ(read_text_file(d / "out.txt"), fs::canonical(d).string() + "\n");
  EXPECT_EQ(read_text_file(d / "err.txt"), "forty two\n");
  EXPECT_FALSE(c.running());
  fs::remove_all(d);
}

TEST(ChildProcess, StartFailuresAreErrorsInTheCaller) {
  EXPECT_THROW(ChildProcess::start({"/nonexistent/program"}), IoError);
  SpawnOptions o;
  o.cwd = "/nonexistent/folder";
  try {
    ChildProcess::start({"true"}, o);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder"), std::string::npos) << e.what();
  }
  o = {};
  o.stderr_path = "/nonexistent/folder/log";
  EXPECT_THROW(ChildProcess::start({"true"}, o), IoError);
}

TEST(ChildProcess, PollTerminateAndSignalsByName) {
  ChildProcess c = ChildProcess::start({"sleep", "30"});
  EXPECT_TRUE(c.running());
  EXPECT_FALSE(c.poll());
  const ExitStatus s = c.terminate(5.0);
  EXPECT_EQ(s.signal, SIGTERM);
  EXPECT_EQ(s.exit_code, -1);
  EXPECT_EQ(describe(s), "killed by SIGTERM");
  // A program that ignores SIGTERM is killed after the grace period, with its whole group.
  const fs::path d = fresh("group");
  SpawnOptions o;
  o.stdout_path = d / "pid";
  ChildProcess stubborn =
      ChildProcess::start({"sh", "-c", "trap '' TERM; sleep 30 & echo $!; wait; wait"}, o);
  pid_t grandchild = 0;
  for (int i = 0; i < 200 && grandchild == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::ifstream in(d / "pid");
    in >> grandchild;
  }
  ASSERT_GT(grandchild, 0);
  EXPECT_EQ(stubborn.terminate(0.3).signal, SIGKILL);
  EXPECT_TRUE(ends_within(grandchild, 2.0)) << "the group's other member ended too";
  fs::remove_all(d);
}

TEST(ChildProcess, DestroyingARunningChildEndsIt) {
  pid_t pid = 0;
  {
    ChildProcess c = ChildProcess::start({"sleep", "30"});
    pid = c.pid();
    EXPECT_TRUE(alive(pid));
  }
  EXPECT_FALSE(alive(pid));
}

TEST(ChildProcess, ChildrenEndWhenTheirParentIsKilled) {
  // A helper process starts a child and is then killed with SIGKILL (no destructors run): the
  // child must still end, through the parent-death signal.
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  const pid_t helper = fork();
  ASSERT_GE(helper, 0);
  if (helper == 0) {
    close(p[0]);
    ChildProcess c = ChildProcess::start({"sleep", "30"});
    const pid_t cp = c.pid();
    (void)!write(p[1], &cp, sizeof cp);
    pause();
    _exit(0);
  }
  close(p[1]);
  pid_t child = 0;
  ASSERT_EQ(read(p[0], &child, sizeof child), static_cast<ssize_t>(sizeof child));
  close(p[0]);
  EXPECT_TRUE(alive(child));
  kill(helper, SIGKILL);
  waitpid(helper, nullptr, 0);
  EXPECT_TRUE(ends_within(child, 3.0));
  SpawnOptions keep;
  keep.end_with_parent = false;
  ChildProcess survivor = ChildProcess::start({"true"}, keep);
  EXPECT_EQ(survivor.wait().exit_code, 0);
}
