// CLI11 checks shared by the subcommands, so that impossible option values are usage errors
// (exit 2) found while parsing, before any work starts.
#pragma once

#include <cmath>
#include <string>

#include <CLI/CLI.hpp>

#include "gg/texture/estimate_texture.h"

namespace gg::cli {

// A finite number > 0 (CLI::PositiveNumber lets NaN and inf through).
inline CLI::Validator positive_finite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0.0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (used != text.size()) return "'" + text + "' is not a number";
        if (!std::isfinite(v) || v <= 0.0) return "must be a finite number > 0, got " + text;
        return {};
      },
      "POSITIVE");
}

// An integer >= 0 (CLI::NonNegativeNumber prints its range as a 300-digit number).
inline CLI::Validator non_negative_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        long long v = 0;
        std::size_t used = 0;
        try {
          v = std::stoll(text, &used);
        } catch (const std::exception&) {
          return "'" + text + "' is not an integer >= 0";
        }
        if (used != text.size() || v < 0) return "'" + text + "' is not an integer >= 0";
        return {};
      },
      "INT>=0");
}

// A texture atlas size: kMinTextureSize..kMaxTextureSize, or also 0 (no texture) when allowed.
inline CLI::Validator texture_size(bool allow_zero) {
  return CLI::Validator(
      [allow_zero](std::string& text) -> std::string {
        long v = 0;
        std::size_t used = 0;
        try {
          v = std::stol(text, &used);
        } catch (const std::exception&) {
          return "'" + text + "' is not an integer";
        }
        if (used != text.size()) return "'" + text + "' is not an integer";
        if ((allow_zero && v == 0) || (v >= kMinTextureSize && v <= kMaxTextureSize)) return {};
        return "must be " + std::string(allow_zero ? "0 (no texture) or " : "") +
               std::to_string(kMinTextureSize) + ".." + std::to_string(kMaxTextureSize) + ", got " + text;
      },
      allow_zero ? "0 or 16..8192" : "16..8192");
}

// A non-empty value (e.g. --out "").
inline CLI::Validator non_empty() {
  return CLI::Validator([](std::string& text) -> std::string { return text.empty() ? "must not be empty" : ""; },
                        "");
}

}  // namespace gg::cli
