// The small exception hierarchy used at module boundaries. The CLI maps each type to an exit code:
// InvalidInputError and IoError -> 3 (bad input), everything else -> 4 (internal error).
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

// Exit codes documented in the README.
enum ExitCode : int { kExitOk = 0, kExitUsage = 2, kExitBadInput = 3, kExitInternal = 4 };

}  // namespace gg
