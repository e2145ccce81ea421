#pragma once
// `habanero evaluate`: every controller of a file on every seed of a range, on N threads, into
// one CSV. Results do not depend on the thread count: every run owns its simulation and its
// seeded streams, and rows are written in (controller, seed) order.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/mission_run.h"
#include "sim/model_set.h"

namespace habanero::app {

/// One line of a controllers file: an FSM string, `random-walk` or `nn:PATH`, with a label.
struct ControllerLine {
  int line = 0;
  /// `LABEL: <controller>` gives it ([A-Za-z0-9_.-]+, then a colon and a space; not `nn`, which
  /// reads as a network line); a line without one is `line<N>`, N its 1-based line number.
  std::string label;
  std::string text;  ///< the controller, without its label
  ControllerChoice choice;
};

/// Reads a controllers file: one controller per line, optionally labelled, `#` starts a comment,
/// blank lines are skipped. Throws UsageError "file:line: ..." (with the FSM error's position) on
/// a bad line, a label used twice, or when the file holds no controller.
std::vector<ControllerLine> read_controllers(const std::string& path);

/// Parses "A..B" (inclusive, A <= B) or a single seed "A"; errors name `flag` (the option given).
std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text,
                                                         const std::string& flag = "--seeds");

struct EvaluateOptions {
  ModelSources sources;
  RunSetup run;  // seed ignored: taken from the range
  std::string controllers_file;
  std::uint64_t first_seed = 1, last_seed = 1;
  int jobs = 1;
  std::string out;  // CSV path; empty: stdout
  bool progress = true;
  const std::atomic<bool>* stop = nullptr;
  /// Every run's model drawn from this perturbation file, keyed by (perturb_seed, the run's
  /// seed) as design draws them (apps/model_draws.h); empty: none.
  std::filesystem::path perturb;
  std::uint64_t perturb_seed = 1;
  /// Recordings (docs/recordings.md) of the runs on seeds record_first..record_last, every
  /// controller, into this folder as LABEL-seedN.zip; empty: none.
  std::filesystem::path record_dir;
  std::uint64_t record_first = 1, record_last = 0;
};

struct EvaluationRow {
  std::string label;
  int controller = 0;  ///< 0-based, in the file's order
  std::uint64_t seed = 0;
  double score = 0.0, cost = 0.0, wall_seconds = 0.0;
  int warnings = 0;
  std::string mission, profile, model_hash;
};

/// One run of `controller` on `seed` in `models`: its row (as evaluate writes it; `controller`
/// is the row's 0-based controller index).
EvaluationRow evaluate_one(const ModelSet& models, const RunSetup& base,
                           const ControllerLine& line, int controller, std::uint64_t seed,
                           const std::atomic<bool>* stop = nullptr,
                           const ModelSources* sources = nullptr,
                           const std::filesystem::path& record_file = {});

/// The recording file of `label` on `seed` in `dir`: LABEL-seedN.zip.
std::filesystem::path recording_file(const std::filesystem::path& dir, const std::string& label,
                                     std::uint64_t seed);

/// Runs the evaluation; rows in (controller, seed) order.
std::vector<EvaluationRow> run_evaluate(const EvaluateOptions& options);

/// CSV header and row format of `evaluate --out`: label,controller,seed,score,cost,warnings,
/// mission,profile,model_hash,wall_seconds (the wall time last: the only column that depends on
/// the machine and the thread count).
extern const char* const kEvaluationHeader;
std::string evaluation_csv(const std::vector<EvaluationRow>& rows);

}  // namespace habanero::app
