#include <gtest/gtest.h>

#include "gg/core/errors.h"
#include "gg/core/process.h"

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
