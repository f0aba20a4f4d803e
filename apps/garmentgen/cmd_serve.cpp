#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "commands.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/serve/studio_server.h"

namespace gg::cli {

void register_serve(CLI::App& app) {
  struct Args {
    serve::ServeOptions o;
    std::string workspace = "garmentgen-studio", web_root;
    double max_upload_mb = 20.0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("serve", "The studio: a local web app to make, view and pull garments");
  cmd->add_option("--port", a->o.port, "TCP port (0: any free port)")->capture_default_str()->check(CLI::Range(0, 65535));
  cmd->add_option("--host", a->o.host,
                  "Address to listen on (default loopback only; anything else is reachable from the network)")
      ->capture_default_str();
  cmd->add_option("--workspace", a->workspace, "Folder for jobs and results (kept across restarts)")
      ->capture_default_str();
  cmd->add_option("--web-root", a->web_root, "Folder with the built page (default: <bin>/../web/studio)");
  cmd->add_option("--max-upload-mb", a->max_upload_mb, "Largest request body in MB")
      ->capture_default_str()->check(CLI::Range(0.01, 4096.0));
  cmd->add_option("--max-queue", a->o.max_queued, "Jobs that may wait in the queue")
      ->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->callback([a] {
    namespace fs = std::filesystem;
    serve::ServeOptions o = a->o;
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("/proc/self/exe: cannot find the garmentgen executable");
    o.garmentgen = self;
    o.workspace = fs::absolute(a->workspace);
    o.web_root = a->web_root.empty() ? self.parent_path().parent_path() / "web" / "studio"
                                     : fs::absolute(a->web_root);
    if (!fs::exists(o.web_root / "index.html")) {
      throw InvalidInputError(fmt::format("{}: no index.html (build the page: cmake --build build)",
                                          o.web_root.string()));
    }
    o.max_upload_bytes = static_cast<std::size_t>(a->max_upload_mb * 1024.0 * 1024.0);
    if (!serve::is_loopback_host(o.host)) {
      // Always shown, even with --quiet: the studio has no authentication.
      std::fprintf(stderr,
                   "garmentgen: warning: listening on %s: anyone who can reach this address can run "
                   "jobs and read their results (the studio has no authentication)\n",
                   o.host.c_str());
    }
    // SIGINT/SIGTERM end the server cleanly (a running job is stopped and queued for next time).
    sigset_t sigs;
    sigemptyset(&sigs);
    sigaddset(&sigs, SIGINT);
    sigaddset(&sigs, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
    serve::StudioServer server(o);
    const int port = server.bind();
    // Started: what the workspace scan warned about is printed now, later warnings at once.
    gg::release_warnings();
    const std::string host = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
    info("garmentgen serve: http://{}:{}/  (workspace {}; Ctrl-C to stop)", host, port, o.workspace.string());
    std::fflush(stderr);
    std::thread signals([&server, sigs] {
      int sig = 0;
      sigwait(&sigs, &sig);
      server.stop();
    });
    server.listen();
    // listen() also returns on a failure: wake the signal thread so it can be joined.
    pthread_kill(signals.native_handle(), SIGTERM);
    signals.join();
  });
}

}  // namespace gg::cli
