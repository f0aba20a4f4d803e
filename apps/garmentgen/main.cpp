// garmentgen: template mesh + one image -> simulation-ready textured 3D garment.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "commands.h"
#include "model_options.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/parallel.h"

int main(int argc, char** argv) {
  CLI::App app{
      "garmentgen: turn a garment template mesh and one image into a simulation-ready, textured 3D "
      "garment.\nExit codes: 0 ok, 2 usage error, 3 bad input, 4 internal error."};
  app.set_version_flag("--version", [] {
    return std::string("garmentgen ") + GG_VERSION + " (" + gg::cli::models_description() + ")";
  });
  app.require_subcommand(1);
  app.fallthrough();  // global options such as --quiet may follow the subcommand
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Print nothing but errors")->configurable(false);
  int threads = 0;
  app.add_option("--threads", threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 4096))
      ->configurable(false);
  app.parse_complete_callback([&] {
    if (quiet) gg::set_verbosity(gg::Verbosity::kQuiet);
    if (threads > 0) {
      gg::set_num_threads(threads);
      cv::setNumThreads(threads);
    }
  });

  gg::cli::register_inspect(app);
  gg::cli::register_deform(app);
  gg::cli::register_compare(app);
  gg::cli::register_shape(app);
  gg::cli::register_render(app);
  gg::cli::register_generate(app);
  gg::cli::register_inflate(app);
  gg::cli::register_texture(app);
  gg::cli::register_paint(app);
  gg::cli::register_body(app);
  gg::cli::register_fit(app);
  gg::cli::register_serve(app);
  gg::cli::register_simulate(app);
  gg::cli::register_resize(app);
  gg::cli::register_batch(app);
  gg::cli::register_templates(app);
  gg::cli::register_evaluate(app);

  // Every failure is exactly one line on stderr: "garmentgen: error: <file or option>: <problem>".
  // Warnings are held while the command runs and printed only when it succeeds (gg/core/log.h).
  auto fail = [](int code, std::string message) {
    gg::discard_warnings();
    for (char& c : message) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    while (!message.empty() && message.back() == ' ') message.pop_back();
    std::fprintf(stderr, "garmentgen: error: %s\n", message.c_str());
    return code;
  };
  gg::hold_warnings();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(gg::kExitUsage, e.what());
  } catch (const gg::UsageError& e) {
    return fail(gg::kExitUsage, e.what());
  } catch (const gg::InvalidInputError& e) {
    return fail(gg::kExitBadInput, e.what());
  } catch (const gg::IoError& e) {
    return fail(gg::kExitBadInput, e.what());
  } catch (const gg::TopologyError& e) {
    return fail(gg::kExitBadInput, e.what());
  } catch (const gg::SolverError& e) {
    return fail(gg::kExitBadInput, e.what());
  } catch (const std::exception& e) {
    return fail(gg::kExitInternal, std::string("internal error: ") + e.what());
  }
  gg::release_warnings();
  return gg::kExitOk;
}
