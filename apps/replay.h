#pragma once
// `habanero replay`: what a recording (apps/recording.h) gives without simulating again.
#include <nlohmann/json.hpp>
#include <string>

namespace habanero::app {

struct ReplayOptions {
  std::string recording;
  /// The run's CSV trace, byte for byte what `simulate --trace` wrote; empty for none.
  std::string trace_file;
};

/// Reads the recording and writes what was asked; returns a summary (mission, profile, seed,
/// robots, steps, score, format version). Throws core::UsageError on a damaged recording.
nlohmann::json run_replay(const ReplayOptions& options);

}  // namespace habanero::app
