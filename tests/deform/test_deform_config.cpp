// Config files are strict: a value that does not fit its type is an error, never converted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "gg/core/errors.h"
#include "gg/deform/deform_config.h"

namespace fs = std::filesystem;

namespace {

std::string load_error(const std::string& json) {
  const fs::path p = fs::temp_directory_path() / ("gg_config_" + std::to_string(getpid()) + ".json");
  std::ofstream(p) << json;
  try {
    gg::load_deform_config(p);
  } catch (const gg::InvalidInputError& e) {
    fs::remove(p);
    return e.what();
  }
  fs::remove(p);
  return "";
}

}  // namespace

TEST(DeformConfig, ValuesThatDoNotFitTheirTypeAreRefused) {
  for (const auto& [json, text] : std::vector<std::pair<std::string, std::string>>{
           {R"({"iterations": 2.5})", "'iterations' must be an integer"},
           {R"({"iterations": 1e12})", "'iterations' must be an integer"},
           {R"({"iterations": -3})", "iterations must be >= 0"},
           {R"({"iterations": "40"})", "'iterations' must be an integer"},
           {R"({"iterations": true})", "'iterations' must be an integer"},
           {R"({"seed": -1})", "'seed' must be an integer in 0..18446744073709551615"},
           {R"({"seed": 1e30})", "'seed' must be an integer"},
           {R"({"seed": 0.5})", "'seed' must be an integer"},
           {R"({"views": 4294967297})", "'views' must be an integer"},
           {R"({"learning_rate": "fast"})", "'learning_rate' must be a finite number"},
           {R"({"protect_openings": 1})", "'protect_openings' must be true or false"},
           {R"({"iterations": 40, "iterations": 50})", "key 'iterations' appears twice"},
           {R"({"weights": {"cd": 1, "cd": 2}})", "key 'cd' appears twice"},
           {R"({"weights": {"bogus": 1}})", "unknown loss weight 'bogus'"},
           {R"({"rollback_lr_factor": 2})", "rollback_lr_factor"},
       }) {
    const std::string m = load_error(json);
    EXPECT_NE(m.find(text), std::string::npos) << json << " -> '" << m << "'";
  }
}

TEST(DeformConfig, ExactValuesAreAccepted) {
  const fs::path p = fs::temp_directory_path() / ("gg_config_ok_" + std::to_string(getpid()) + ".json");
  std::ofstream(p) << R"({"iterations": 40.0, "seed": 18446744073709551615, "learning_rate": 0.01,
                          "weights": {"cd": 3}, "nested_ok": null})";
  EXPECT_THROW(gg::load_deform_config(p), gg::InvalidInputError);  // unknown key
  std::ofstream(p) << R"({"iterations": 40.0, "seed": 18446744073709551615, "learning_rate": 0.01,
                          "weights": {"cd": 3}})";
  const gg::DeformConfig c = gg::load_deform_config(p);
  EXPECT_EQ(c.iterations, 40);
  EXPECT_EQ(c.seed, 18446744073709551615ull);
  EXPECT_DOUBLE_EQ(c.weight("cd"), 3.0);
  fs::remove(p);
}
