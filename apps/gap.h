#pragma once
// `habanero gap`: how controllers fare outside the model they were designed in. Every
// controller of a file runs on the same seeds in the design model and in each pseudo-reality
// (apps/realities.h); the result is a long CSV and a report with, per controller, the scores in
// each model, the drop, the paired Wilcoxon test, and how the realities re-rank the controllers
// (Kendall's tau, the pairs that swap). docs/gap.md.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/evaluate.h"
#include "apps/mpi_backend.h"
#include "apps/realities.h"

namespace habanero::app {

struct GapOptions {
  /// The design model: mission, profile, models folder, --set overrides, noise, robots, duration.
  ModelSources sources;
  RunSetup run;
  std::string controllers_file;
  std::uint64_t first_seed = 1, last_seed = 10;
  /// Either a folder `habanero realities` wrote, or a perturbation file and a count (the
  /// realities are then drawn into OUT/realities with `realities_seed`).
  std::filesystem::path realities_dir;
  std::filesystem::path perturb;
  int count = 0;
  std::uint64_t realities_seed = 1;
  /// Scored real runs (a CSV: label, seed, tracking[, events], paths relative to it): the
  /// model "real" (docs/gap.md). With or without pseudo-realities.
  std::filesystem::path real_runs;
  int jobs = 1;
  std::filesystem::path out;
  /// Continue the study in `out`: models already run are read back, the others run.
  bool resume = false;
  bool progress = true;
  const std::atomic<bool>* stop = nullptr;
  /// Rank 0 of `mpirun -np N habanero gap ...`: the runs go to ranks 1..N-1 (serve_gap).
  MpiSession* mpi = nullptr;
  /// Recordings of the runs on seeds record_first..record_last in every model, into
  /// OUT/recordings/MODEL/ (docs/recordings.md).
  bool record = false;
  std::uint64_t record_first = 1, record_last = 0;
};

/// One row of gap.csv.
struct GapRow {
  std::string label;
  std::string model;  ///< "design" or a reality's folder name
  int reality = 0;    ///< 0 for the design model
  std::uint64_t seed = 0;
  double score = 0.0, cost = 0.0;
  std::string model_hash;
  /// The run's own time (evaluate's wall_seconds: preparing and simulating it); not in gap.csv,
  /// which depends on nothing but the study.
  double wall_seconds = 0.0;
};

struct GapResult {
  std::vector<GapRow> rows;
  int models = 0;      ///< the design model and the realities
  int simulated = 0;   ///< models run now (the others were read back on --resume)
};

/// Runs the study and writes OUT/gap.json (its options), OUT/runs/MODEL.csv (evaluate's CSV of
/// each model, the unit of --resume), OUT/gap.csv and OUT/report.{md,json}. Throws UsageError
/// on bad options, an existing OUT without --resume, or a --resume whose options differ from
/// gap.json (naming the difference); core::Interrupted on a signal (finished models are kept).
GapResult run_gap(const GapOptions& options);

/// Ranks > 0 of an MPI study: run the tasks rank 0 sends (a model, a controller, a seed)
/// until it releases them.
void serve_gap(const GapOptions& options, MpiSession& mpi);

/// Kendall's tau-b between two rankings' values (R: cor(x, y, method = "kendall")); NaN when
/// either is constant. Throws std::invalid_argument unless both have the same size >= 2.
double kendall_tau_b(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace habanero::app
