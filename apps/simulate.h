#pragma once
// `habanero simulate`: one run of a scenario with a built-in controller, optional trace.
#include <atomic>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "apps/model_set.h"
#include "robots/epuck/swarm.h"

namespace habanero::app {

struct SimulateOptions {
  ModelSources sources;
  std::optional<int> robots;
  std::optional<double> duration;
  std::uint64_t seed = 1;
  bool noise = true;
  std::optional<world::Pose2> pose;
  /// Constant wheel speeds for every robot, m/s (the built-in test controller).
  double wheel_left = 0.0, wheel_right = 0.0;
  /// CSV trace path; empty for none.
  std::string trace_file;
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
