#pragma once
// `habanero evaluate`: every controller of a file on every seed of a range, on N threads, into
// one CSV. Results do not depend on the thread count: every run owns its simulation and its
// seeded streams, and rows are written in (controller, seed) order.
#include <atomic>
#include <string>
#include <vector>

#include "apps/mission_run.h"
#include "apps/model_set.h"

namespace habanero::app {

/// One line of a controllers file: an FSM string, or `random-walk`.
struct ControllerLine {
  int line = 0;
  std::string text;
  ControllerChoice choice;
};

/// Reads a controllers file: one controller per line, `#` starts a comment, blank lines are
/// skipped. Throws UsageError "file:line: ..." (with the FSM error's position) on a bad line or
/// when the file holds no controller.
std::vector<ControllerLine> read_controllers(const std::string& path);

/// Parses "A..B" (inclusive, A <= B) or a single seed "A".
std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text);

struct EvaluateOptions {
  ModelSources sources;
  RunSetup run;  // seed ignored: taken from the range
  std::string controllers_file;
  std::uint64_t first_seed = 1, last_seed = 1;
  int jobs = 1;
  std::string out;  // CSV path; empty: stdout
  bool progress = true;
  const std::atomic<bool>* stop = nullptr;
};

struct EvaluationRow {
  int controller = 0;
  std::uint64_t seed = 0;
  double score = 0.0, cost = 0.0, wall_seconds = 0.0;
  int warnings = 0;
};

/// Runs the evaluation; rows in (controller, seed) order.
std::vector<EvaluationRow> run_evaluate(const EvaluateOptions& options);

/// CSV header and row format of `evaluate --out`.
extern const char* const kEvaluationHeader;
std::string evaluation_csv(const std::vector<EvaluationRow>& rows);

}  // namespace habanero::app
