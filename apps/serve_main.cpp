// `habanero serve ...`: a program of its own, which `habanero` executes, so that the web
// server's libraries (cpp-httplib with OpenSSL and Brotli) are not loaded at every start of
// `habanero` (irace starts one per evaluation).
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>

#include "apps/exit_code.h"
#include "apps/physics_linked.h"
#include "apps/serve.h"
#include "core/allocator.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  habanero::core::keep_freed_memory();  // core/allocator.h
  // The server links the physics code in (the viewer's pictures): nothing to load.
  habanero::app::use_physics_plugin(habanero::app::linked_physics_plugin());
  habanero::app::ServeOptions so;
  std::string models_dir = HABANERO_MODELS_DIR;
  CLI::App app{
      "habanero serve: a local web server with the FSM editor and the run viewer "
      "(docs/serve.md)"};
  app.name("habanero serve");
  app.add_option("--host", so.host, "Interface to listen on (a loopback one unless --allow-remote)")
      ->capture_default_str();
  app.add_option("--port", so.port, "Port (0: any free one, printed)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app.add_flag("--allow-remote", so.allow_remote,
               "Listen on other interfaces than loopback: whoever reaches the port can run "
               "simulations and read the folders given");
  app.add_option("--recordings", so.recordings,
                 "Folder of recordings (simulate --record) the browser may open; repeatable")
      ->check(CLI::ExistingDirectory);
  app.add_option("--designs", so.designs,
                 "Design folder (design --out), or a folder of them; repeatable")
      ->check(CLI::ExistingDirectory);
  app.add_option("--runs", so.runs, "Where the browser's runs are recorded")->capture_default_str();
  app.add_option("--models", models_dir, "Folder of the shipped model files")
      ->capture_default_str();
  app.add_option("--queue", so.queue, "Runs waiting or running at most")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--workers", so.workers, "Runs simulated at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--max-robots", so.max_robots, "Most robots a run may ask for")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app.add_option("--max-duration", so.max_duration, "Longest run a browser may ask for, s")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1e6));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "habanero serve: " << e.what() << "\nRun with --help for more information.\n";
    return 2;
  }
  so.models_dir = models_dir;
  so.stop = &g_stop;
  so.on_listening = [](const std::string& url) {
    std::cout << "habanero serve: listening on " << url << std::endl;
    std::cerr << "habanero serve: open " << url << " in a browser; Ctrl-C stops" << std::endl;
  };
  // Ctrl-C and SIGTERM stop the server; a run in progress is interrupted and leaves no file.
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  habanero::core::remove_temporaries_on_fatal_signals();
  return habanero::app::exit_code("habanero serve", [&] {
    habanero::app::run_serve(so);
    std::cerr << "habanero serve: stopped\n";
    return 0;
  });
}
