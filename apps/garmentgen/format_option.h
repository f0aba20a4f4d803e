// The `--format obj,glb,ply,usda` option shared by generate and deform: checked while parsing, so a
// bad list is a usage error (exit 2) naming the unknown entry.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "gg/core/errors.h"
#include "gg/pipeline/garment_files.h"

namespace gg::cli {

inline CLI::Validator mesh_formats_validator() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        try {
          parse_mesh_formats(value);
        } catch (const InvalidInputError& e) {
          return e.what();
        }
        return {};
      },
      "obj,glb,ply,usda");
}

}  // namespace gg::cli
