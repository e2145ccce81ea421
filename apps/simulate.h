#pragma once
// `habanero simulate`: one run of a scenario with a built-in controller, optional trace.
#include <atomic>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "apps/mission_run.h"
#include "robots/epuck/swarm.h"
#include "sim/model_set.h"

namespace habanero::app {

struct SimulateOptions {
  ModelSources sources;
  RunSetup run;
  ControllerChoice controller;
  /// CSV trace path; empty for none.
  std::string trace_file;
  /// The run as a tracking log (docs/calibration.md §1.3: time_s,robot,x_m,y_m,yaw_rad,
  /// v_left_m_s,v_right_m_s, from t = 0) and the events `habanero score` needs
  /// (apps/score.h); empty for none. Scoring the two gives this run's score.
  std::string tracking_out;
  std::string events_out;
  /// Top-down MP4 of the run (a frame per control step, 30 frames/s: 3 x real time) and a
  /// top-down PNG of its end; empty for none.
  std::string video;
  std::string snapshot;
  /// A recording of the run (docs/recordings.md); empty for none.
  std::string record;
  /// A progress line on stderr while a video is written.
  bool progress = true;
  /// PNG of the floor's coloured fraction at the end (one pixel per cell); empty for none.
  std::string floor_out;
  /// Camera images of robot `camera_robot` every `camera_every` control steps into this folder.
  std::string camera_dump;
  int camera_robot = 0;
  int camera_every = 1;
  /// Print the warnings of the models, the set-up and the run's health on stderr (--json
  /// carries them in warning_messages instead; the world's messages go to stderr either way).
  bool warnings_to_stderr = true;
  /// Polled once per control step; when it becomes true the run throws core::Interrupted.
  const std::atomic<bool>* stop = nullptr;
};

struct TraceRow {
  double t;
  int robot;
  epuck::Pose3 pose;
  double v_left, v_right;
};

/// Called once per robot per control step with the state at the end of the step.
using TraceSink = std::function<void(const TraceRow&)>;

/// Runs the simulation; returns the result object printed by --json. Throws UsageError or
/// ModelError on bad input, before anything is written.
nlohmann::json run_simulate(const SimulateOptions& options, const TraceSink& extra_sink = {});

/// Writes a trace row as CSV (shortest round-trip decimal form of each double).
void write_trace_row(std::ostream& out, const TraceRow& row);
extern const char* const kTraceHeader;

}  // namespace habanero::app
