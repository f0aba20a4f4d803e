#include <gtest/gtest.h>

#include <filesystem>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndLeavesNoTemporary) {
  const gg::test::TempDir temp;
  const fs::path dir = temp.path();
  const fs::path p = dir / "a.txt";
  gg::write_text_file(p, "hello");
  EXPECT_EQ(gg::read_text_file(p), "hello");
  int n = 0;
  for (auto& e : fs::directory_iterator(dir)) (void)e, ++n;
  EXPECT_EQ(n, 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, FailedWriteKeepsOldFile) {
  const gg::test::TempDir temp;
  const fs::path dir = temp.path();
  const fs::path p = dir / "a.txt";
  gg::write_text_file(p, "old");
  EXPECT_THROW(gg::write_atomically(p, [](const fs::path& tmp) {
    gg::write_text_file(tmp, "partial");
    throw gg::IoError("boom");
  }),
               gg::IoError);
  EXPECT_EQ(gg::read_text_file(p), "old");
  fs::remove_all(dir);
}

TEST(AtomicFile, MissingFileNamesPath) {
  try {
    gg::read_text_file("/nonexistent/file.obj");
    FAIL();
  } catch (const gg::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/file.obj"), std::string::npos);
  }
}
