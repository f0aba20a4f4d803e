// The small exception hierarchy used at module boundaries. The CLI maps each type to an exit code:
// UsageError -> 2; InvalidInputError, IoError, TopologyError and SolverError -> 3 (bad input: the
// input cannot be processed); anything else -> 4 (internal error).
#pragma once

#include <stdexcept>
#include <string>

namespace gg {

// Base of every error garmentgen throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The user's input is wrong: bad file contents, impossible parameters, empty meshes.
class InvalidInputError : public Error {
 public:
  using Error::Error;
};

// An option value is impossible (out of range, not finite, an unknown name): found before any work.
class UsageError : public Error {
 public:
  using Error::Error;
};

// A file cannot be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

// A mesh does not have the connectivity an algorithm needs (e.g. non-manifold where manifold is
// required).
class TopologyError : public Error {
 public:
  using Error::Error;
};

// A numerical solver failed (factorisation not positive definite, NaN that cannot be recovered).
class SolverError : public Error {
 public:
  using Error::Error;
};

// Runs fn(); a bad-input error it throws whose message does not already start with `source` is
// rethrown as the same type with "<source>: " in front, so that every error names the file.
template <class F>
decltype(auto) with_source(const std::string& source, F&& fn) {
  const auto named = [&](const Error& e) {
    const std::string m = e.what();
    return m.rfind(source + ":", 0) == 0 ? m : source + ": " + m;
  };
  try {
    return fn();
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(named(e));
  } catch (const TopologyError& e) {
    throw TopologyError(named(e));
  } catch (const SolverError& e) {
    throw SolverError(named(e));
  }
}

// Exit codes documented in the README.
enum ExitCode : int { kExitOk = 0, kExitUsage = 2, kExitBadInput = 3, kExitInternal = 4 };

}  // namespace gg
