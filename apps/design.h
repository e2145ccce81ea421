#pragma once
// `habanero design --method habanero`: Iterated F-race over the Habanero space, each target run
// a mission simulation, evaluated on N threads. Every completed evaluation is appended to a
// journal in the output folder as it finishes, so an interrupted design (Ctrl-C, a killed
// process) resumes with --resume DIR without losing or repeating evaluations: the race replays
// the journal and carries on, and ends with the same evaluation log as an uninterrupted run.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/mission_run.h"
#include "sim/model_set.h"
#include "apps/mpi_backend.h"

namespace habanero::app {

struct DesignOptions {
  ModelSources sources;
  RunSetup run;  // seed ignored: the race draws instance seeds
  std::string method = "habanero";
  long budget = 5000;
  std::uint64_t seed = 1;
  int jobs = 1;
  std::filesystem::path out;
  bool resume = false;
  /// With resume: the design flags given on the command line ("--mission", "--budget", ...).
  /// Each must agree exactly with design.json (only -j and MPI may differ).
  std::vector<std::string> given;
  /// With resume, from design.json: the model files the design was started with and its model
  /// hash; the models resolved now must be the same.
  std::vector<ModelFile> recorded_models;
  std::string recorded_model_hash;
  /// Noise injection: every simulation's model drawn from this perturbation file, keyed by
  /// (perturb_seed, instance seed) (apps/model_draws.h); empty: none.
  std::filesystem::path perturb;
  std::uint64_t perturb_seed = 1;
  std::string recorded_perturb_hash;  ///< with resume, from design.json
  bool progress = true;
  const std::atomic<bool>* stop = nullptr;
  /// Evaluate on MPI worker ranks instead of threads (this process is rank 0).
  MpiSession* mpi = nullptr;
};

struct DesignOutcome {
  /// The FSM string (habanero) or the network file's path (evopheromone).
  std::string best_fsm;
  double best_mean_cost = 0.0;
  long evaluations = 0;
  long replayed = 0;   ///< evaluations served from the journal on --resume
  long simulated = 0;  ///< evaluations simulated by this run (each appended to the journal)
  std::string brief;
  std::string report;
  /// Wall time of the whole design and of the evaluator calls in it, s: their difference is
  /// the racing and sampling overhead.
  double wall_seconds = 0.0;
  double evaluating_seconds = 0.0;
};

/// The cost of one controller (an FSM string, or a network in the network-file format) on one
/// seed: what every backend runs for an evaluation.
double evaluate_controller(const ModelSet& models, const RunSetup& setup, const MpiTask& task,
                    const std::atomic<bool>* stop = nullptr);

/// The options a design was started with (its design.json), for --resume. Throws UsageError
/// naming the difference when a flag in options.given disagrees with design.json, and naming
/// design.json when its content is not the one its journal was started with.
DesignOptions resolved_for_resume(const DesignOptions& options);

/// An MPI worker rank of a design: loads the same models and runs tasks until released.
void serve_design(const DesignOptions& options, MpiSession& mpi);

/// Runs (or resumes) a design; writes into options.out: best.txt (the FSM string),
/// iterations.csv, evaluations.csv (every evaluation in the race's order), candidates.csv,
/// summary.txt, design.json (the options, for --resume) and journal.csv (the checkpoint); with
/// --perturb, draws.csv (every instance's drawn values).
DesignOutcome run_design(const DesignOptions& options);

}  // namespace habanero::app
