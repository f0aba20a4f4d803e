#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gg/batch/manifest.h"
#include "gg/core/errors.h"
#include "test_temp_dir.h"

namespace fs = std::filesystem;
using namespace gg;

namespace {

// A stand-in for generate's schema: a few options of each kind, and a check that refuses
// non-numeric iterations the way generate's parser does.
GenerateSchema test_schema() {
  GenerateSchema s;
  s.options = {{"image", OptionKind::kValue},       {"template", OptionKind::kValue},
               {"prompt", OptionKind::kValue},      {"out", OptionKind::kValue},
               {"iterations", OptionKind::kValue},  {"texture-size", OptionKind::kValue},
               {"sketch", OptionKind::kFlag},       {"weight", OptionKind::kList},
               {"mask", OptionKind::kValue}};
  s.check = [](const std::vector<std::string>& args) {
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == "--iterations" && args[i + 1].find_first_not_of("0123456789") != std::string::npos) {
        throw std::runtime_error("--iterations: Value " + args[i + 1] + " not INT");
      }
    }
  };
  return s;
}

struct Dir {
  fs::path p;
  explicit Dir(const std::string& name) : p(gg::test::unique_temp_path("gg_manifest_" + name)) {
    fs::remove_all(p);
    fs::create_directories(p);
    for (const char* f : {"a.png", "b.png", "c d.png"}) std::ofstream(p / f) << "x";
  }
  ~Dir() { fs::remove_all(p); }
};

std::string error_of(const std::string& text, ManifestFormat f, const Dir& d) {
  try {
    parse_manifest(text, f, d.p / "jobs.txt", d.p / "out", test_schema());
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Manifest, JsonLinesJobsBecomeGenerateArguments) {
  Dir d("jsonl");
  const std::string text =
      "{\"image\": \"a.png\", \"template\": \"tshirt\", \"out\": \"shirts/a\", \"options\": "
      "{\"iterations\": 30, \"sketch\": true, \"weight\": {\"sil\": 2.5}, \"texture_size\": 128}}\n"
      "\n"
      "{\"image\": \"b.png\", \"options\": \"--iterations 40 --weight lap=5 --weight cd=20\"}\n"
      "{\"image\": \"c d.png\", \"id\": \"third\", \"prompt\": \"red wool\", \"options\": {\"sketch\": false}}\n";
  const Manifest m = parse_manifest(text, ManifestFormat::kJsonLines, d.p / "jobs.jsonl", d.p / "out", test_schema());
  ASSERT_EQ(m.jobs.size(), 3u);
  EXPECT_EQ(m.dir, d.p);
  EXPECT_EQ(m.jobs[0].line, 1);
  EXPECT_EQ(m.jobs[0].id, "shirts_a");
  EXPECT_EQ(m.jobs[0].out, d.p / "out" / "shirts" / "a");
  const std::vector<std::string> a0 = {"--image", "a.png", "--template", "tshirt", "--iterations", "30",
                                       "--sketch", "--texture-size", "128", "--weight", "sil=2.5",
                                       "--out", (d.p / "out" / "shirts" / "a").string()};
  // Object keys come in JSON order (sorted); compare as sets of option groups via the full list.
  std::vector<std::string> got = m.jobs[0].args;
  EXPECT_EQ(got.size(), a0.size());
  for (const std::string& w : a0) EXPECT_NE(std::find(got.begin(), got.end(), w), got.end()) << w;
  EXPECT_EQ(m.jobs[1].line, 3);
  EXPECT_EQ(m.jobs[1].id, "b");  // from the image's name
  const std::vector<std::string> a1 = {"--image", "b.png", "--iterations", "40", "--weight", "lap=5",
                                       "--weight", "cd=20", "--out", (d.p / "out" / "b").string()};
  EXPECT_EQ(m.jobs[1].args, a1);
  EXPECT_EQ(m.jobs[2].id, "third");
  EXPECT_EQ(m.jobs[2].out, d.p / "out" / "third");
  const std::vector<std::string> a2 = {"--image", "c d.png", "--prompt", "red wool", "--out",
                                       (d.p / "out" / "third").string()};
  EXPECT_EQ(m.jobs[2].args, a2);
}

TEST(Manifest, CsvWithQuotedCellsSpanningLines) {
  Dir d("csv");
  const std::string text =
      "image,template,options,out\n"
      "a.png,dress,\"{\"\"iterations\"\": 25}\",first\n"
      "\"c d.png\",,\"--weight sil=1\n--sketch\",second\n"
      "b.png,skirt,,third\n";
  const Manifest m = parse_manifest(text, ManifestFormat::kCsv, d.p / "jobs.csv", d.p / "out", test_schema());
  ASSERT_EQ(m.jobs.size(), 3u);
  EXPECT_EQ(m.jobs[0].line, 2);
  EXPECT_EQ(m.jobs[1].line, 3);
  EXPECT_EQ(m.jobs[2].line, 5);  // the quoted cell of line 3 ended on line 4
  EXPECT_EQ(m.jobs[0].args, (std::vector<std::string>{"--image", "a.png", "--template", "dress", "--iterations",
                                                        "25", "--out", (d.p / "out" / "first").string()}));
  EXPECT_EQ(m.jobs[1].args, (std::vector<std::string>{"--image", "c d.png", "--weight", "sil=1", "--sketch",
                                                        "--out", (d.p / "out" / "second").string()}));
  EXPECT_EQ(m.jobs[2].template_spec, "skirt");
}

TEST(Manifest, EveryBadLineIsCountedAndTheFirstExplained) {
  Dir d("bad");
  const std::string text =
      "{\"image\": \"a.png\"}\n"
      "{\"image\": \"b.png\", \"options\": {\"iters\": 3}}\n"
      "{\"image\": \"missing.png\"}\n"
      "not json\n"
      "{\"image\": \"b.png\", \"options\": {\"iterations\": \"many\"}, \"out\": \"x\"}\n"
      "{\"image\": \"a.png\", \"colour\": \"red\"}\n";
  const std::string e = error_of(text, ManifestFormat::kJsonLines, d);
  EXPECT_NE(e.find("jobs.txt: line 2: unknown option 'iters' (generate has no --iters)"), std::string::npos) << e;
  EXPECT_NE(e.find("4 more bad lines: 3, 4, 5, 6"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";

  EXPECT_NE(error_of("{\"image\": \"missing.png\"}\n", ManifestFormat::kJsonLines, d).find("line 1: image 'missing.png' not found"),
            std::string::npos);
  EXPECT_NE(error_of("{\"image\": \"a.png\", \"options\": {\"iterations\": \"many\"}}\n", ManifestFormat::kJsonLines, d)
                .find("line 1: --iterations: Value many not INT"),
            std::string::npos);
  EXPECT_NE(error_of("{\"image\": \"a.png\", \"options\": {\"sketch\": 1}}\n", ManifestFormat::kJsonLines, d)
                .find("flag"),
            std::string::npos);
  EXPECT_NE(error_of("{\"image\": \"a.png\", \"options\": {\"out\": \"x\"}}\n", ManifestFormat::kJsonLines, d)
                .find("field of the job itself"),
            std::string::npos);
  EXPECT_NE(error_of("{\"prompt\": \"a red dress\"}\n", ManifestFormat::kJsonLines, d).find("line 1: no image"),
            std::string::npos);
  EXPECT_NE(error_of("\n\n", ManifestFormat::kJsonLines, d).find("no jobs"), std::string::npos);
}

TEST(Manifest, OutputFoldersMustBeDistinctAndOurOwn) {
  Dir d("outs");
  const auto e1 = error_of("{\"image\": \"a.png\", \"out\": \"r\"}\n{\"image\": \"b.png\", \"out\": \"r/inner\"}\n",
                           ManifestFormat::kJsonLines, d);
  EXPECT_NE(e1.find("line 2: out '" + (d.p / "out" / "r" / "inner").string() + "' is inside the out of line 1"),
            std::string::npos)
      << e1;
  const auto e2 = error_of("{\"image\": \"a.png\"}\n{\"image\": \"a.png\"}\n", ManifestFormat::kJsonLines, d);
  EXPECT_NE(e2.find("line 2: id 'a' is also the id of line 1"), std::string::npos) << e2;
  EXPECT_NE(error_of("{\"image\": \"a.png\", \"out\": \"logs\"}\n", ManifestFormat::kJsonLines, d).find("written by the batch"),
            std::string::npos);
  EXPECT_NE(error_of("{\"image\": \"a.png\", \"out\": \"../elsewhere\"}\n", ManifestFormat::kJsonLines, d).find("inside the output root"),
            std::string::npos);
  EXPECT_NE(error_of("{\"image\": \"a.png\", \"id\": \"a/b\"}\n", ManifestFormat::kJsonLines, d).find("id 'a/b'"),
            std::string::npos);
}

TEST(Manifest, CsvErrorsNameTheirLines) {
  Dir d("csverr");
  EXPECT_NE(error_of("image,colour\na.png,red\n", ManifestFormat::kCsv, d).find("line 1: unknown column 'colour'"),
            std::string::npos);
  EXPECT_NE(error_of("image,out\na.png,x\nb.png\n", ManifestFormat::kCsv, d).find("line 3: 1 cells, but the header has 2"),
            std::string::npos);
  EXPECT_NE(error_of("image,out\na.png,\"open\n", ManifestFormat::kCsv, d).find("malformed CSV"), std::string::npos);
}

TEST(Manifest, FormatFromExtensionOrContent) {
  EXPECT_EQ(detect_manifest_format("x.csv", "{"), ManifestFormat::kCsv);
  EXPECT_EQ(detect_manifest_format("x.jsonl", "image"), ManifestFormat::kJsonLines);
  EXPECT_EQ(detect_manifest_format("x.txt", "  {\"image\": 1}"), ManifestFormat::kJsonLines);
  EXPECT_EQ(detect_manifest_format("x.txt", "image,out\n"), ManifestFormat::kCsv);
}
