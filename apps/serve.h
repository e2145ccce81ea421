#pragma once
// `habanero serve`: a local web server for the browser viewer and FSM editor (docs/serve.md).
// It serves the single-page application of apps/web/ (built into the program, no network
// access), checks FSM strings with the parser, runs FSMs in a bounded queue (each run recorded,
// docs/recordings.md) and gives the browser the recordings and design folders it was started
// with. Everything from the browser is untrusted: sizes are bounded, parameters checked, and a
// file is named by a folder's number and a path inside it, never by a path of its own.
#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace habanero::app {

struct ServeOptions {
  /// Interface to listen on; anything but loopback (127.0.0.0/8, ::1, localhost) needs
  /// allow_remote.
  std::string host = "127.0.0.1";
  /// Port; 0 takes a free one (printed when listening).
  int port = 8787;
  bool allow_remote = false;
  /// Folders of recordings (simulate --record) the browser may open, searched recursively.
  std::vector<std::filesystem::path> recordings;
  /// Design folders (design --out), or folders holding some: their best and elite FSMs.
  std::vector<std::filesystem::path> designs;
  /// Where the browser's runs are recorded (created if missing).
  std::filesystem::path runs = "habanero-runs";
  /// Shipped model files (the missions the browser may choose from).
  std::filesystem::path models_dir;
  /// Runs waiting or running at most; more are refused (HTTP 429) until one ends.
  int queue = 8;
  /// Runs simulated at once.
  int workers = 1;
  /// Bounds on a run asked for by the browser.
  int max_robots = 100;
  double max_duration = 600.0;
  /// Polled; when it becomes true the server stops (queued runs are dropped, a running one is
  /// interrupted and leaves no file).
  const std::atomic<bool>* stop = nullptr;
  /// Called once listening, with the URL (tests and scripts read it from stdout too).
  std::function<void(const std::string& url)> on_listening;
};

/// Serves until options.stop becomes true. Throws core::UsageError on bad options (a folder
/// missing, a non-loopback host without allow_remote, a port taken).
void run_serve(const ServeOptions& options);

/// The editor's catalogue: behaviours and conditions with their parameters, keys, ranges and
/// defaults (the FSM grammar of docs/fsm.md).
nlohmann::json fsm_catalogue();

/// Checks an AutoMoDe string with the parser: {"ok": true, "canonical", "fsm" (states with
/// every parameter, transitions' destinations absolute), "warnings"} or {"ok": false, "error"
/// (the parser's message), "key" (the key token at fault, e.g. "--rwm0", when the message
/// names one), "character" (1-based, when it names one)}.
nlohmann::json check_fsm(const std::string& text);

}  // namespace habanero::app
