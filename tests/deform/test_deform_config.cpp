// Config files are strict: a value that does not fit its type is an error, never converted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "gg/core/errors.h"
#include "gg/deform/deform_config.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;

namespace {

std::string load_error(const std::string& json) {
  const fs::path p = gg::test::fresh_temp_dir("gg_config") / "config.json";
  std::ofstream(p) << json;
  try {
    gg::load_deform_config(p);
  } catch (const gg::InvalidInputError& e) {
    fs::remove_all(p.parent_path());
    return e.what();
  }
  fs::remove_all(p.parent_path());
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
           {R"({"embed_every": 0})", "embed_every must be >= 1"},
           {R"({"rollback_lr_factor": 2})", "rollback_lr_factor"},
           {R"({"polish_min_angle": 60})", "polish_min_angle must be in [0, 60)"},
           {R"({"coarse_samples": 8})", "coarse_samples 0 or >= 16"},
           {R"({"coarse_views": -1})", "coarse_views >= 0"},
       }) {
    const std::string m = load_error(json);
    EXPECT_NE(m.find(text), std::string::npos) << json << " -> '" << m << "'";
  }
}

TEST(DeformConfig, ExactValuesAreAccepted) {
  const fs::path p = gg::test::fresh_temp_dir("gg_config_ok") / "config.json";
  std::ofstream(p) << R"({"iterations": 40.0, "seed": 18446744073709551615, "learning_rate": 0.01,
                          "weights": {"cd": 3}, "nested_ok": null})";
  EXPECT_THROW(gg::load_deform_config(p), gg::InvalidInputError);  // unknown key
  std::ofstream(p) << R"({"iterations": 40.0, "seed": 18446744073709551615, "learning_rate": 0.01,
                          "weights": {"cd": 3}})";
  const gg::DeformConfig c = gg::load_deform_config(p);
  EXPECT_EQ(c.iterations, 40);
  EXPECT_EQ(c.seed, 18446744073709551615ull);
  EXPECT_DOUBLE_EQ(c.weight("cd"), 3.0);
  fs::remove_all(p.parent_path());
}

// Every key to_json writes is read back by deform_config_from_json: a config with every value
// changed from its default survives JSON -> config -> JSON unchanged, and a file that sets one key
// changes that key only.
TEST(DeformConfig, EveryKeyRoundTripsThroughJson) {
  const nlohmann::json defaults = gg::to_json(gg::DeformConfig{});
  nlohmann::json changed = defaults;
  int n = 0;
  for (auto& [key, value] : changed.items()) {
    if (value.is_boolean()) {
      value = !value.get<bool>();
    } else if (value.is_number_unsigned() || value.is_number_integer()) {
      value = value.get<std::int64_t>() + 16;  // sizes stay valid (0 or >= 16 where 0 means off)
    } else if (value.is_number_float()) {
      // Stay inside every documented range (factors in (0, 1), rates and weights positive).
      value = value.get<double>() * 0.75;
    } else if (value.is_object()) {
      for (auto& [name, w] : value.items()) w = w.get<double>() + 0.5;
    } else {
      ADD_FAILURE() << "key '" << key << "' has a type this test does not change: " << value.dump();
    }
    ++n;
  }
  EXPECT_GE(n, 10);
  const gg::DeformConfig c = gg::deform_config_from_json(changed, "changed.json");
  EXPECT_EQ(gg::to_json(c), changed);
  EXPECT_NE(gg::to_json(c), defaults);

  for (const auto& [key, value] : changed.items()) {
    const gg::DeformConfig one = gg::deform_config_from_json(nlohmann::json{{key, value}}, "one.json");
    nlohmann::json expected = defaults;
    if (value.is_object()) {
      for (const auto& [name, w] : value.items()) expected[key][name] = w;
    } else {
      expected[key] = value;
    }
    EXPECT_EQ(gg::to_json(one), expected) << key;
  }
}
