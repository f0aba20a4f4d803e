// The LibTorch plug-in as the CLI uses it: garmentgen does not link LibTorch and maps it only when
// a model is loaded; the plug-in is found beside the executable or in ../lib/garmentgen/ (never
// in the current directory), or where GARMENTGEN_TORCH_PLUGIN says; a plug-in that is missing, is
// not one, or is from another interface version fails with one line naming the option, exit 3
// and no output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli/cli_runner.h"
#include "test_temp_dir.h"
#include "tiny_models.h"

namespace fs = std::filesystem;

namespace {

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

std::string shell_quoted(const fs::path& p) {
  std::string q(1, '\'');  // built by appending: GCC 12 warns falsely (-Wrestrict) on "'" + s + "'"
  q += p.string();
  q += '\'';
  return q;
}

// `exe args` with GARMENTGEN_TORCH_PLUGIN set to `plugin`, or unset when it is empty.
CliResult run_with_plugin(const std::string& plugin, const std::string& args,
                          const fs::path& exe = GG_CLI_PATH) {
  const std::string env =
      plugin.empty() ? "env -u GARMENTGEN_TORCH_PLUGIN "
                     : "env GARMENTGEN_TORCH_PLUGIN=" + shell_quoted(fs::path(plugin)) + " ";
  return run_shell(env + shell_quoted(exe) + " " + args);
}

bool contains(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

TEST(ModelsPlugin, GarmentgenDoesNotLinkLibTorch) {
  // The executable's dependencies (NEEDED, transitively) have no LibTorch; the plug-in's have
  // (the check can see it).
  const CliResult exe = run_shell("ldd " + shell_quoted(GG_CLI_PATH));
  ASSERT_EQ(exe.code, 0) << exe.out;
  EXPECT_FALSE(contains(exe.out, "libtorch")) << exe.out;
  EXPECT_FALSE(contains(exe.out, "libc10")) << exe.out;
  const CliResult plugin = run_shell("ldd " + shell_quoted(GG_TORCH_PLUGIN_PATH));
  ASSERT_EQ(plugin.code, 0) << plugin.out;
  EXPECT_TRUE(contains(plugin.out, "libtorch_cpu")) << plugin.out;

  // At run time (the dynamic loader's own log): --help loads no LibTorch; --version, which loads
  // the plug-in to report it, does.
  const CliResult help = run_with_plugin("", "--help", GG_CLI_PATH);
  ASSERT_EQ(help.code, 0);
  const CliResult help_libs = run_shell("env -u GARMENTGEN_TORCH_PLUGIN LD_DEBUG=libs " +
                                        shell_quoted(GG_CLI_PATH) + " --help");
  ASSERT_EQ(help_libs.code, 0);
  ASSERT_TRUE(contains(help_libs.out, "calling init:"))
      << help_libs.out.substr(0, 2000);  // LD_DEBUG worked
  EXPECT_FALSE(contains(help_libs.out, "libtorch")) << help_libs.out;
  EXPECT_FALSE(contains(help_libs.out, "garmentgen-torch.so"));
  const CliResult version_libs = run_shell("env -u GARMENTGEN_TORCH_PLUGIN LD_DEBUG=libs " +
                                           shell_quoted(GG_CLI_PATH) + " --version");
  ASSERT_EQ(version_libs.code, 0);
  EXPECT_TRUE(contains(version_libs.out, "libtorch_cpu.so")) << version_libs.out.substr(0, 2000);
}

class PluginCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(run_cli("shape tshirt --edge-length 0.1 --out " + (dir_ / "t.obj").string()).code, 0);
    ASSERT_EQ(
        run_cli("shape tunic-guide --edge-length 0.15 --out " + (dir_ / "g.obj").string()).code, 0);
    gg::test::write_tiny_encoder(dir_ / "enc.pt", 8);
    gg::test::write_tiny_lpips(dir_ / "lpips.pt");
  }
  std::string deform(const fs::path& out) const {
    return "deform --quiet --template " + (dir_ / "t.obj").string() + " --guide " +
           (dir_ / "g.obj").string() + " --iterations 2 --embed-model " +
           (dir_ / "enc.pt").string() + " --out " + out.string();
  }
  std::string evaluate(const std::string& option, const fs::path& model,
                       const fs::path& out) const {
    const std::string picture =
        option == "--clip-model" ? " --image " + (dir_ / "t.obj").string() : "";
    return "evaluate --quiet --result " + (dir_ / "t.obj").string() + " --guide " +
           (dir_ / "g.obj").string() + picture + " --view-size 64 --samples 200 " + option + " " +
           model.string() + " --out " + out.string();
  }
  gg::test::TempDir dir_;
};

// GARMENTGEN_TORCH_PLUGIN: the named copy of the plug-in is the one loaded and used.
TEST_F(PluginCli, TheEnvironmentVariableNamesThePlugin) {
  fs::create_directories(dir_ / "elsewhere");
  const fs::path copy = dir_ / "elsewhere" / "my-torch-plugin.so";
  fs::copy_file(GG_TORCH_PLUGIN_PATH, copy);
  const CliResult v = run_with_plugin(copy.string(), "--version");
  EXPECT_EQ(v.code, 0) << v.out;
  EXPECT_TRUE(contains(v.out, "(LibTorch 1.")) << v.out;
  EXPECT_TRUE(contains(v.out, "plug-in " + copy.string() + ")")) << v.out;
  const CliResult d = run_with_plugin(copy.string(), deform(dir_ / "out"));
  EXPECT_EQ(d.code, 0) << d.out;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report.json"));
}

// Every way the plug-in can fail to load: one line naming the option, exit 3, nothing written;
// --version still answers (exit 0) and says why the models are unavailable.
TEST_F(PluginCli, UnloadablePluginsFailWithOneLineNamingTheOption) {
  std::ofstream(dir_ / "text.so") << "not a shared library\n";
  const struct {
    std::string plugin, problem;
  } cases[] = {
      {(dir_ / "missing.so").string(),
       (dir_ / "missing.so").string() + " (from GARMENTGEN_TORCH_PLUGIN): no such file"},
      {(dir_ / "text.so").string(), (dir_ / "text.so").string() + ": cannot be loaded ("},
      {GG_NO_ENTRY_PLUGIN_PATH,
       "not a garmentgen plug-in (no garmentgen_model_plugin entry point)"},
      {GG_WRONG_ABI_PLUGIN_PATH, "interface version 9999, this garmentgen needs 1"},
      {GG_OTHER_BUILD_PLUGIN_PATH,
       "built as 'garmentgen 0.0.0 (another build)', this garmentgen is 'garmentgen "},
      {"garmentgen-torch.so",
       "GARMENTGEN_TORCH_PLUGIN=garmentgen-torch.so: the plug-in path must be absolute"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const fs::path out = dir_ / ("out" + std::to_string(k++));
    const CliResult d = run_with_plugin(c.plugin, deform(out));
    EXPECT_EQ(d.code, 3) << d.out;
    EXPECT_EQ(lines(d.out), 1) << d.out;
    EXPECT_EQ(d.out.rfind("garmentgen: error: --embed-model: ", 0), 0u) << d.out;
    EXPECT_TRUE(contains(d.out, c.problem)) << c.problem << "\n" << d.out;
    EXPECT_FALSE(fs::exists(out)) << d.out;

    const CliResult e = run_with_plugin(c.plugin, evaluate("--clip-model", dir_ / "enc.pt", out));
    EXPECT_EQ(e.code, 3) << e.out;
    EXPECT_EQ(lines(e.out), 1) << e.out;
    EXPECT_EQ(e.out.rfind("garmentgen: error: --clip-model: ", 0), 0u) << e.out;
    EXPECT_TRUE(contains(e.out, c.problem)) << e.out;
    EXPECT_FALSE(fs::exists(out));
    const CliResult l =
        run_with_plugin(c.plugin, evaluate("--lpips-model", dir_ / "lpips.pt", out));
    EXPECT_EQ(l.code, 3) << l.out;
    EXPECT_EQ(l.out.rfind("garmentgen: error: --lpips-model: ", 0), 0u) << l.out;
    EXPECT_FALSE(fs::exists(out));

    const CliResult v = run_with_plugin(c.plugin, "--version");
    EXPECT_EQ(v.code, 0) << v.out;
    EXPECT_TRUE(contains(v.out, "(LibTorch plug-in unavailable: ")) << v.out;
    EXPECT_FALSE(contains(v.out, "unavailable: LibTorch plug-in")) << v.out;
    EXPECT_TRUE(contains(v.out, c.problem)) << v.out;
  }
  // generate, before any stage runs.
  ASSERT_EQ(
      run_cli("example-image tshirt --height 128 --out " + (dir_ / "photo.png").string()).code, 0);
  const CliResult g =
      run_with_plugin((dir_ / "missing.so").string(),
                      "generate --quiet --image " + (dir_ / "photo.png").string() + " --template " +
                          (dir_ / "t.obj").string() + " --embed-model " +
                          (dir_ / "enc.pt").string() + " --out " + (dir_ / "gen").string());
  EXPECT_EQ(g.code, 3) << g.out;
  EXPECT_EQ(lines(g.out), 1) << g.out;
  EXPECT_EQ(g.out.rfind("garmentgen: error: --embed-model: LibTorch plug-in " +
                            (dir_ / "missing.so").string(),
                        0),
            0u)
      << g.out;
  EXPECT_FALSE(fs::exists(dir_ / "gen"));
  // A missing model file is the model's problem, found before any plug-in is looked for.
  const CliResult m =
      run_with_plugin((dir_ / "missing.so").string(),
                      "deform --quiet --template " + (dir_ / "t.obj").string() + " --guide " +
                          (dir_ / "g.obj").string() + " --embed-model " +
                          (dir_ / "no.pt").string() + " --out " + (dir_ / "m").string());
  EXPECT_EQ(m.code, 3) << m.out;
  EXPECT_TRUE(contains(m.out, "no.pt: cannot open the model file")) << m.out;
}

// Without the variable: <exe dir>/garmentgen-torch.so, then <exe dir>/../lib/garmentgen/; a
// plug-in in the current directory is never loaded.
TEST_F(PluginCli, FoundBesideTheExecutableOrInLibGarmentgen) {
  const fs::path prefix = dir_ / "prefix";
  fs::create_directories(prefix / "bin");
  fs::create_directories(dir_ / "cwd");
  const fs::path exe = prefix / "bin" / "garmentgen";
  fs::copy_file(GG_CLI_PATH, exe);
  fs::copy_file(GG_TORCH_PLUGIN_PATH,
                dir_ / "cwd" / "garmentgen-torch.so");  // a working one, in the cwd
  const std::string in_cwd = "cd " + shell_quoted(dir_ / "cwd") +
                             " && env -u GARMENTGEN_TORCH_PLUGIN " + shell_quoted(exe) + " ";

  const fs::path out = dir_ / "out";
  CliResult r = run_shell(in_cwd + deform(out));
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_TRUE(contains(r.out, "--embed-model: the LibTorch plug-in is not installed: neither " +
                                  (prefix / "bin" / "garmentgen-torch.so").string() + " nor " +
                                  (prefix / "lib" / "garmentgen" / "garmentgen-torch.so").string() +
                                  " exists"))
      << r.out;
  EXPECT_FALSE(fs::exists(out));

  fs::create_directories(prefix / "lib" / "garmentgen");
  fs::copy_file(GG_TORCH_PLUGIN_PATH, prefix / "lib" / "garmentgen" / "garmentgen-torch.so");
  r = run_shell(in_cwd + "--version");
  EXPECT_TRUE(contains(
      r.out, "plug-in " + (prefix / "lib" / "garmentgen" / "garmentgen-torch.so").string()))
      << r.out;
  r = run_shell(in_cwd + deform(out));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "report.json"));

  // Beside the executable comes first.
  std::ofstream(prefix / "bin" / "garmentgen-torch.so") << "not a shared library\n";
  r = run_shell(in_cwd + deform(dir_ / "out2"));
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_TRUE(
      contains(r.out, (prefix / "bin" / "garmentgen-torch.so").string() + ": cannot be loaded"))
      << r.out;
}

}  // namespace
