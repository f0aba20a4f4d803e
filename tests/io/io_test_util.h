// Helpers shared by the mesh I/O tests: a private temporary folder per test, exact matrix
// comparison, and a check that a call throws a given exception type whose message contains given text.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_temp_dir.h"

namespace gg::test {


// Same shape and exactly the same values (no tolerance: the readers must round-trip exactly).
template <typename A, typename B>
inline bool same(const A& a, const B& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace gg::test

// Expects `stmt` to throw exactly type E (or a subclass) with a message containing `text`.
#define GG_EXPECT_THROW_MSG(stmt, E, text)                                          \
  do {                                                                              \
    try {                                                                           \
      stmt;                                                                         \
      ADD_FAILURE() << "expected " #E " from " #stmt;                               \
    } catch (const E& e_) {                                                         \
      EXPECT_NE(std::string(e_.what()).find(text), std::string::npos)               \
          << "message: " << e_.what() << "\nexpected to contain: " << (text);       \
    } catch (const std::exception& e_) {                                            \
      ADD_FAILURE() << "wrong exception type from " #stmt ": " << e_.what();        \
    }                                                                               \
  } while (0)
