#pragma once
// `habanero score`: a mission's objective computed from a recorded run — the tracked poses of
// real robots (docs/calibration.md §1.3), and what the arena logged that the objective needs
// (STOP: when the light came on). The role of the original's experiments-loop-functions-ros.
// docs/score.md.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/model_set.h"

namespace habanero::app {

struct ScoreOptions {
  /// The mission (and models: its objective, the control step that samples the run).
  ModelSources sources;
  std::filesystem::path tracking;
  std::filesystem::path events;  ///< empty: none
  /// The run's length, s (default: the mission's); the log must cover it.
  std::optional<double> duration;
  /// The log's time of the run's start, s (default: the earliest time in the log).
  std::optional<double> start;
};

/// Scores the run: positions at every control step k·dt (k = 1 .. duration/dt) after the start,
/// each robot's interpolated linearly between its two rows around that time (a row at that
/// time is used as it is), fed to the mission's objective as a simulation feeds it. Returns
/// {mission, objective, sense, score, cost, robots, steps, duration, start, tracking (file,
/// hash), events, warnings, warning_messages}. Throws core::ModelError (a bad log or events
/// file, with file:line) or core::UsageError (a log that does not cover the run, a STOP run
/// without its event).
nlohmann::json run_score(const ScoreOptions& options);

/// The events file a simulated run writes (`simulate --events-out`) and `score` reads:
/// `event,time_s[,block]` rows; `stop`: the STOP mission's light comes on.
std::string events_csv(const ModelSet& models, double stop_time, const std::string& block);

}  // namespace habanero::app
