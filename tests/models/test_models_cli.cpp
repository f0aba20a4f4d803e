// The models through the CLI as a user runs them: deform/generate with --embed-model (the
// embedding distance falls over the run), evaluate with --clip-model/--lpips-model, and bad
// model files (one line, exit 3, no output).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.h"
#include "test_temp_dir.h"
#include "tiny_models.h"

namespace fs = std::filesystem;

namespace {

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(gg::test::read_file(p)); }

std::vector<double> distances(const nlohmann::json& report) {
  std::vector<double> d;
  for (const auto& e : report.at("embedding_distance")) d.push_back(e.at("distance").get<double>());
  return d;
}

double mean_of(const std::vector<double>& v, std::size_t from, std::size_t to) {
  return std::accumulate(v.begin() + long(from), v.begin() + long(to), 0.0) / double(to - from);
}

class ModelsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(run_cli("shape tshirt --edge-length 0.08 --out " + (dir_ / "t.obj").string()).code, 0);
    ASSERT_EQ(run_cli("shape tunic-guide --edge-length 0.1 --out " + (dir_ / "g.obj").string()).code, 0);
    gg::test::write_tiny_encoder(dir_ / "enc.pt", 8);
  }
  std::string deform(const std::string& extra, const fs::path& out) const {
    return "deform --quiet --template " + (dir_ / "t.obj").string() + " --guide " + (dir_ / "g.obj").string() +
           " --out " + out.string() + " " + extra;
  }
  gg::test::TempDir dir_;
};

// Only the embedding loss (and the regularisers) drive the shape: its distance must fall.
TEST_F(ModelsCli, DeformWithAnEmbedModelLowersTheEmbeddingDistance) {
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli(deform("--iterations 40 --weight cd=0 --weight cdrev=0 --weight 2d=0 --embed-model " +
                                     (dir_ / "enc.pt").string(), out));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json rep = read_json(out / "report.json");
  EXPECT_DOUBLE_EQ(rep["config"]["weights"]["embed"].get<double>(), 4.0);  // the paper's default
  const std::vector<double> d = distances(rep);
  ASSERT_EQ(d.size(), 40u);
  EXPECT_LT(mean_of(d, 32, 40), 0.8 * mean_of(d, 0, 8)) << rep["embedding_distance"].dump();

  // --embed-every 5: evaluated at 0, 5, ..., 35 only.
  const fs::path every = dir_ / "every";
  const CliResult e = run_cli(deform("--iterations 40 --embed-every 5 --embed-model " + (dir_ / "enc.pt").string(), every));
  ASSERT_EQ(e.code, 0) << e.out;
  const nlohmann::json rep5 = read_json(every / "report.json");
  ASSERT_EQ(rep5["embedding_distance"].size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(rep5["embedding_distance"][k]["iteration"].get<int>(), int(5 * k));
  EXPECT_EQ(rep5["config"]["embed_every"].get<int>(), 5);
}

TEST_F(ModelsCli, GenerateWithAnEmbedModelLowersTheEmbeddingDistance) {
  const fs::path img = dir_ / "photo.png", out = dir_ / "gen";
  ASSERT_EQ(run_cli("example-image longsleeve --height 256 --out " + img.string()).code, 0);
  const CliResult r = run_cli("generate --quiet --image " + img.string() + " --template " + (dir_ / "t.obj").string() +
                              " --texture-size 0 --iterations 40 --weight embed=20 --embed-model " +
                              (dir_ / "enc.pt").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json rep = read_json(out / "report.json");
  const nlohmann::json* deformation = &rep;
  if (!rep.contains("embedding_distance") && rep.contains("deformation")) deformation = &rep["deformation"];
  ASSERT_TRUE(deformation->contains("embedding_distance")) << rep.dump().substr(0, 2000);
  const std::vector<double> d = distances(*deformation);
  ASSERT_GE(d.size(), 16u);
  EXPECT_LT(mean_of(d, d.size() - 8, d.size()), mean_of(d, 0, 8)) << (*deformation)["embedding_distance"].dump();
}

TEST_F(ModelsCli, BadModelFilesFailWithOneLineAndNoOutput) {
  std::ofstream(dir_ / "text.pt") << "not a model\n";
  gg::test::write_wrong_shape_encoder(dir_ / "shape.pt");
  const struct {
    std::string file, message;
  } cases[] = {{"text.pt", "text.pt: not a TorchScript model"},
               {"shape.pt", "shape.pt: the model's output for 2x3x224x224 input has shape [2, 3, 1]"}};
  for (const auto& c : cases) {
    const fs::path out = dir_ / ("out_" + c.file);
    const CliResult r = run_cli(deform("--iterations 2 --embed-model " + (dir_ / c.file).string(), out));
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_EQ(r.out.rfind("garmentgen: error: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
    const fs::path eval = dir_ / ("eval_" + c.file);
    const CliResult e = run_cli("evaluate --quiet --result " + (dir_ / "t.obj").string() + " --image " +
                                (dir_ / "t.obj").string() + " --clip-model " + (dir_ / c.file).string() +
                                " --out " + eval.string());
    EXPECT_EQ(e.code, 3) << e.out;
    EXPECT_EQ(lines(e.out), 1) << e.out;
    EXPECT_NE(e.out.find(c.message), std::string::npos) << e.out;
    EXPECT_FALSE(fs::exists(eval));
  }
  // A model with the weight set to 0 would be unused: refused, as is an embed weight without one.
  const CliResult zero = run_cli(deform("--weight embed=0 --embed-model " + (dir_ / "enc.pt").string(), dir_ / "z"));
  EXPECT_EQ(zero.code, 2) << zero.out;
  EXPECT_NE(zero.out.find("--embed-model: the weight 'embed' is 0"), std::string::npos) << zero.out;
  const CliResult every = run_cli(deform("--embed-every 3", dir_ / "e"));
  EXPECT_EQ(every.code, 2) << every.out;
  EXPECT_FALSE(fs::exists(dir_ / "z"));
  EXPECT_FALSE(fs::exists(dir_ / "e"));
}

TEST(ModelsVersion, SaysLibTorchIsIn) {
  const CliResult r = run_cli("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("(LibTorch "), std::string::npos) << r.out;
}

// evaluate's model metrics on known cases: a result against itself has LPIPS 0 in every view,
// and a picture that is one of the result's own textured renders has CLIP similarity 1 there.
TEST_F(ModelsCli, EvaluateReportsClipSimilarityAndLpips) {
  gg::test::write_tiny_lpips(dir_ / "lpips.pt");
  const fs::path res = dir_ / "t.obj";
  const fs::path self = dir_ / "self";
  CliResult r = run_cli("evaluate --quiet --result " + res.string() + " --guide " + res.string() +
                        " --view-size 64 --samples 500 --lpips-model " + (dir_ / "lpips.pt").string() +
                        " --out " + self.string());
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json m = read_json(self / "metrics.json");
  EXPECT_NEAR(m["metrics"]["lpips_guide_max"].get<double>(), 0.0, 1e-9) << m["metrics"].dump();
  ASSERT_EQ(m["views"].size(), 36u);
  EXPECT_TRUE(m["views"][5].contains("lpips_guide"));

  const fs::path both = dir_ / "both";
  r = run_cli("evaluate --quiet --result " + res.string() + " --guide " + (dir_ / "g.obj").string() +
              " --view-size 64 --samples 500 --image " + (self / "views" / "result_12.png").string() +
              " --clip-model " + (dir_ / "enc.pt").string() + " --lpips-model " + (dir_ / "lpips.pt").string() +
              " --out " + both.string());
  ASSERT_EQ(r.code, 0) << r.out;
  m = read_json(both / "metrics.json");
  const nlohmann::json& mm = m["metrics"];
  EXPECT_NEAR(m["views"][12]["clip_similarity"].get<double>(), 1.0, 1e-5);  // the picture itself
  EXPECT_NEAR(mm["clip_similarity_max"].get<double>(), 1.0, 1e-5);
  EXPECT_LT(mm["clip_similarity_min"].get<double>(), 0.9999);
  EXPECT_GE(mm["clip_similarity_min"].get<double>(), -1.0);
  EXPECT_GT(mm["lpips_guide_mean"].get<double>(), 1e-4);  // the tunic is not the T-shirt
  const std::string csv = gg::test::read_file(both / "metrics.csv");
  EXPECT_NE(csv.find("clip_similarity_mean"), std::string::npos);
  EXPECT_NE(csv.find("lpips_guide_mean"), std::string::npos);

  // LPIPS without a guide, CLIP without a picture: one line, exit 3, nothing written.
  r = run_cli("evaluate --quiet --result " + res.string() + " --lpips-model " + (dir_ / "lpips.pt").string() +
              " --out " + (dir_ / "noguide").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("--lpips-model needs a guide"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "noguide"));
  r = run_cli("evaluate --quiet --result " + res.string() + " --clip-model " + (dir_ / "enc.pt").string() +
              " --out " + (dir_ / "noimage").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("--clip-model needs the input picture"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "noimage"));
}

}  // namespace
