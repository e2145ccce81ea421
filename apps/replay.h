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

/// What the browser viewer (`habanero serve`) draws of a recording.
struct ViewerOptions {
  /// A floor picture every this many control steps (and at the end); 0: every second, or
  /// fewer for long runs (at most about 90 pictures: a 180 s run's take 8 MB as base64).
  long frame_every = 0;
  /// The floor pictures' longer side, pixels.
  int max_pixels = 320;
};

/// The recording as the viewer reads it (docs/serve.md): the header (without the sources'
/// paths), per robot its x, y, yaw, FSM state and UV module at every step, the lights, the
/// score over time and the floor as PNG pictures (base64) rebuilt as replay rebuilds it. When
/// the run's model files changed, the floor is left out and `floor_note` says why. Throws
/// core::UsageError on a damaged recording.
nlohmann::json viewer_json(const std::string& recording, const ViewerOptions& options = {});

/// Reads the recording and writes what was asked; returns a summary (mission, profile, seed,
/// robots, steps, score, format version). Throws core::UsageError on a damaged recording.
nlohmann::json run_replay(const ReplayOptions& options);

}  // namespace habanero::app
