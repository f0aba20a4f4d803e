#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "gg/core/errors.h"
#include "gg/core/process.h"
#include "test_temp_dir.h"

TEST(Process, SplitsLikeAShellWithoutExpanding) {
  const auto w = gg::split_command(R"(prog --a 'two words' "x \"y\"" $HOME a\ b {out})");
  ASSERT_EQ(w.size(), 7u);
  EXPECT_EQ(w[2], "two words");
  EXPECT_EQ(w[3], "x \"y\"");
  EXPECT_EQ(w[4], "$HOME");
  EXPECT_EQ(w[5], "a b");
  EXPECT_THROW(gg::split_command("prog 'open"), gg::InvalidInputError);
  EXPECT_THROW(gg::split_command("   "), gg::InvalidInputError);
}

TEST(Process, SubstitutesPlaceholdersPerArgument) {
  const auto w = gg::substitute_placeholders({"p", "--in={image}", "{out}"},
                                             {{"image", "a b.png"}, {"out", "o.obj"}});
  EXPECT_EQ(w[1], "--in=a b.png");
  EXPECT_EQ(w[2], "o.obj");
  // Values are never re-interpreted: no shell, and braces inside a value are not placeholders.
  const auto v = gg::substitute_placeholders({"p", "{out}"}, {{"out", "o $(rm -rf x) {image}.png"}});
  EXPECT_EQ(v[1], "o $(rm -rf x) {image}.png");
  EXPECT_THROW(gg::substitute_placeholders({"p", "{nope}"}, {{"out", "o"}}), gg::InvalidInputError);
}

TEST(Process, ReportsExitCodesStderrAndTimeouts) {
  EXPECT_EQ(gg::run_process({"true"}, 10).exit_code, 0);
  const auto r = gg::run_process({"sh", "-c", "echo oops >&2; exit 3"}, 10);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.stderr_text.find("oops"), std::string::npos);
  const auto t = gg::run_process({"sleep", "5"}, 0.3);
  EXPECT_TRUE(t.timed_out);
  EXPECT_EQ(gg::run_process({"/nonexistent/program"}, 10).exit_code, 127);
  try {
    gg::run_process_checked({"sh", "-c", "echo first >&2; echo 'last line' >&2; exit 2"}, 10, "guide");
    FAIL();
  } catch (const gg::InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("guide: 'sh' failed (exit 2): last line"), std::string::npos)
        << e.what();
  }
}

namespace {

// True while `pid` is a live process (a zombie counts as ended).
bool alive(pid_t pid) {
  if (kill(pid, 0) != 0) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_s, comm, state;
  stat >> pid_s >> comm >> state;
  return state != "Z";
}

pid_t read_pid(const std::filesystem::path& p) {
  long v = 0;
  std::ifstream(p) >> v;
  return pid_t(v);
}

std::filesystem::path pid_file(const std::string& name) {
  auto p = gg::test::unique_temp_path("gg_process_" + name);
  std::filesystem::remove(p);
  return p;
}

bool wait_until_dead(pid_t pid, double seconds) {
  for (int i = 0; i < int(seconds * 100) && alive(pid); ++i) usleep(10000);
  return !alive(pid);
}

}  // namespace

// A program that succeeded but left a descendant holding its stderr is not "timed out", and the
// descendant does not outlive the run.
TEST(Process, ASuccessfulChildsLeftoverDescendantIsKilledNotATimeout) {
  const auto f = pid_file("leftover");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = gg::run_process({"sh", "-c", "sleep 30 & echo $! > " + f.string() + "; echo done >&2; exit 0"}, 20);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.stderr_text.find("done"), std::string::npos);
  EXPECT_LT(took, 10.0);
  const pid_t sleeper = read_pid(f);
  ASSERT_GT(sleeper, 0);
  EXPECT_TRUE(wait_until_dead(sleeper, 5.0)) << "the descendant outlived the run";
  std::filesystem::remove(f);
}

TEST(Process, ATimeoutKillsTheWholeProcessGroup) {
  const auto f = pid_file("group");
  const auto r = gg::run_process({"sh", "-c", "sleep 30 & echo $! > " + f.string() + "; wait"}, 0.5);
  EXPECT_TRUE(r.timed_out);
  const pid_t sleeper = read_pid(f);
  ASSERT_GT(sleeper, 0);
  EXPECT_TRUE(wait_until_dead(sleeper, 5.0));
  std::filesystem::remove(f);
}

TEST(Process, AChildKilledByASignalIsReportedByTheSignalsName) {
  const auto r = gg::run_process({"sh", "-c", "kill -SEGV $$"}, 10);
  EXPECT_EQ(r.signal, SIGSEGV);
  EXPECT_FALSE(r.timed_out);
  try {
    gg::run_process_checked({"sh", "-c", "kill -ABRT $$"}, 10, "--painter-cmd");
    FAIL();
  } catch (const gg::InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("--painter-cmd: 'sh' was killed by SIGABRT"), std::string::npos) << e.what();
  }
  EXPECT_EQ(gg::signal_name(SIGKILL), "SIGKILL");
}

TEST(Process, TimeoutsMustBePositiveAndFinite) {
  for (const double t : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(gg::run_process({"true"}, t), gg::InvalidInputError) << t;
  }
}

// SIGTERM to garmentgen while a child runs: the child's group is killed too (in a forked copy of
// this process standing in for garmentgen).
TEST(Process, ASignalThatEndsTheParentEndsTheChildsGroup) {
  const auto f = pid_file("parent");
  const pid_t parent = fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    gg::run_process({"sh", "-c", "sleep 30 & echo $! > " + f.string() + "; wait"}, 60);
    _exit(0);
  }
  pid_t sleeper = 0;
  for (int i = 0; i < 500 && sleeper <= 0; ++i) {
    usleep(10000);
    sleeper = read_pid(f);
  }
  ASSERT_GT(sleeper, 0);
  kill(parent, SIGTERM);
  int status = 0;
  waitpid(parent, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  EXPECT_TRUE(wait_until_dead(sleeper, 5.0)) << "the child's group outlived garmentgen";
  std::filesystem::remove(f);
}
