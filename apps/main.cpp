// The `habanero` command line. Results go to stdout (JSON with --json), logs to stderr.
// Exit codes: 0 success, 2 bad input (flags, model files, overrides), 1 internal error.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "apps/cli.h"
#include "apps/exit_code.h"
#include "core/allocator.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/simd.h"

namespace {

// Set by SIGINT/SIGTERM; long runs poll it and unwind so no output is left half-written.
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

// Runs poll g_stop once per control step, but not every phase polls it (building a world,
// loading, a long single step). A signal must stop every command within a second: if the
// command has not unwound 0.8 s after it, this thread removes the live temporaries and exits
// with the same code 130.
void start_stop_watchdog() {
  std::thread([] {
    while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    habanero::core::remove_live_temporaries();
    static const char message[] = "habanero: interrupted; partial outputs removed\n";
    (void)!::write(2, message, sizeof message - 1);
    ::_exit(130);
  }).detach();
}

}  // namespace

int main(int argc, char** argv) {
  habanero::core::keep_freed_memory();  // core/allocator.h: campaigns run many simulations
  if (const std::string problem = habanero::core::simd::environment_problem(); !problem.empty()) {
    std::fprintf(stderr, "habanero: %s\n", problem.c_str());
    return 2;
  }
  CLI::App app{
      "Habanero: physics-accurate simulation and automatic design of pheromone-laying "
      "e-puck swarms"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "habanero 0.1.0");

  auto commands = habanero::cli::make_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "habanero: " << e.what() << "\n";
    for (const auto& hint : habanero::cli::suggestions(app, argc, argv))
      std::cerr << "habanero: " << hint << "\n";
    std::cerr << "Run with --help for more information.\n";
    return 2;
  }

  // Results go to stdout: a write that fails there (--json > /dev/full) must not exit 0.
  std::atexit([] {
    std::cout.flush();
    if (!std::cout) {
      static const char message[] =
          "habanero: cannot write the result to stdout (I/O error: disk full?)\n";
      (void)!::write(2, message, sizeof message - 1);
      ::_exit(2);
    }
  });
  habanero::core::remove_temporaries_on_fatal_signals();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  start_stop_watchdog();
  return habanero::app::exit_code("habanero", [&] {
    for (const auto& command : commands) {
      if (!command->selected()) continue;
      command->stop = &g_stop;
      command->argv0 = argv[0];
      return command->run();
    }
    return 0;
  });
}
