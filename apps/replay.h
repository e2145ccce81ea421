#pragma once
// `habanero replay`: what a recording (apps/recording.h) gives without simulating again.
#include <nlohmann/json.hpp>
#include <string>

namespace habanero::app {

struct ReplayOptions {
  std::string recording;
  /// The run's CSV trace, byte for byte what `simulate --trace` wrote; empty for none.
  std::string trace_file;
  /// The run's top-down video and end snapshot, pixel for pixel what simulate --video and
  /// --snapshot wrote (the floor rebuilt from the recording); empty for none.
  std::string video;
  std::string snapshot;
  /// A progress line on stderr while a video is written.
  bool progress = true;
};

/// Reads the recording and writes what was asked; returns a summary (mission, profile, seed,
/// robots, steps, score, format version). Throws core::UsageError on a damaged recording.
nlohmann::json run_replay(const ReplayOptions& options);

}  // namespace habanero::app
