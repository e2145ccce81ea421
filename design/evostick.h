#pragma once
// EvoStick (Francesca et al., "AutoMoDe: a novel approach to the automatic design of control
// software for robot swarms", Swarm Intelligence 8, 2014): the elitist neuroevolution that tunes
// the weights of EvoPheromone's network (automode/evopheromone.h). Simulation runs are delegated
// to the caller in batches, as iterated_race.h does.
//
// EvoStick (evostick()), with docs/original.md §8's settings as defaults (EvoStickOptions):
// - Generation 0: `population` networks with every weight drawn from U[-1, 1], as NEAT spawns
//   its first population from a zero-weight start genome (a "cold" mutation of power 1).
// - Every generation draws `seeds_per_generation` distinct simulation seeds; every individual,
//   elites included, is run once on each, and its fitness is the mean of those costs (lower is
//   better: the caller passes costs to minimise). Individuals are ranked by that mean, ties by
//   their position in the population (elites first, in their previous rank).
// - The next generation: the best `elites` are cloned unchanged; each of the other
//   population - elites is a mutant of a parent drawn uniformly from those elites. Mutation
//   adds independent U[-1, 1] noise to every weight (docs/original.md §8: "adds uniform noise
//   U[-1, 1] to weights", read as every weight), then clamps it to [-5, 5].
//   `mutation_probability` < 1 perturbs each weight only with that probability (an extension;
//   the default 1 is the reading above). NEAT's mutate_link_weights, on which the original
//   runs, also replaces or skips some weights at random; that schedule is not reproduced.
// - Budget: counted in simulation runs and never exceeded. A generation costs
//   population x seeds_per_generation runs and is evaluated whole or not at all: the run stops
//   before a generation that does not fit, so up to one generation's worth of budget may be
//   left unused (evaluating part of a generation would rank individuals on different seeds).
// - The result's best network is the best of the last evaluated generation, with its mean cost
//   on that generation's seeds (a selection-biased estimate; post-evaluate it to compare).
//
// Determinism and resumption: randomness comes from core::RandomStream sub-streams of the seed
// ("evostick/initial", "evostick/seeds", "evostick/mutation"); the run consumes them and the
// costs in a fixed order, so a seed, options and costs give the same run whatever order or
// thread the caller evaluates a batch in (results are matched by index). An individual's id
// names its weights (a clone keeps its parent's id), so (id, seed) names one simulation, and a
// run resumes by replaying the costs it already obtained (NetworkReplayEvaluator).
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "automode/evopheromone.h"

namespace habanero::automode {


/// One simulation run the evolution asks for.
struct NetworkEvaluation {
  /// Names the network's weights within the run (ids start at 1, in creation order; clones of
  /// elites keep their id).
  int individual_id = 0;
  int generation = 0;  ///< 0-based
  std::uint64_t seed = 0;
  /// The network with this id; valid for the duration of the evaluator call only.
  const NeuralNetwork* network = nullptr;
};

/// Runs a batch and returns one cost per evaluation, in the batch's order, lower is better.
/// May run the batch in any order, on threads or MPI ranks; may throw (e.g. core::Interrupted)
/// to abandon the run, which can then be resumed (NetworkReplayEvaluator).
using NetworkEvaluator =
    std::function<std::vector<double>(const std::vector<NetworkEvaluation>& batch)>;

/// One evaluation the run made, in the order it asked for them.
struct NetworkEvaluationRecord {
  int generation = 0;
  int individual_id = 0;
  std::uint64_t seed = 0;
  double cost = 0.0;

  friend bool operator==(const NetworkEvaluationRecord&, const NetworkEvaluationRecord&) = default;
};

/// Every network the run created.
struct IndividualRecord {
  int id = 0;
  int parent_id = 0;   ///< the elite it mutates; 0 for generation 0
  int generation = 0;  ///< the generation it first belongs to

  friend bool operator==(const IndividualRecord&, const IndividualRecord&) = default;
};

/// Reported after every generation; also the run's per-generation record.
struct GenerationSummary {
  int generation = 0;                ///< 0-based
  std::vector<std::uint64_t> seeds;  ///< the generation's simulation seeds
  int best_id = 0;
  double best_mean_cost = 0.0;  ///< the best individual's mean over the seeds
  double mean_cost = 0.0;       ///< mean over every evaluation of the generation
  double worst_mean_cost = 0.0;
  std::int64_t evaluations = 0;        ///< used by this generation
  std::int64_t evaluations_total = 0;  ///< used so far by the run
  std::int64_t budget = 0;
  /// Individuals of the generation by rank, best first.
  std::vector<int> ranking;

  friend bool operator==(const GenerationSummary&, const GenerationSummary&) = default;
};

/// Returns false to stop the run after this generation (stop_reason says so). Resume it with
/// NetworkReplayEvaluator.
using EvoStickProgressCallback = std::function<bool(const GenerationSummary&)>;

struct EvoStickOptions {
  /// Total simulation runs, never exceeded; at least one generation's worth. Required.
  std::int64_t max_evaluations = 0;
  std::uint64_t seed = 1;
  int population = 100;
  /// Best individuals cloned into the next generation, and the parents of its mutants.
  int elites = 20;
  int seeds_per_generation = 10;
  /// Mutation noise U[-a, a] added to a weight.
  double mutation_amplitude = 1.0;
  /// Probability that a mutant's weight is perturbed; 1 is EvoStick (every weight).
  double mutation_probability = 1.0;
  /// Generation-0 weights are drawn from U[-a, a].
  double initial_weight_amplitude = 1.0;
  /// 0: as many generations as the budget allows.
  int max_generations = 0;
};

/// Throws core::UsageError naming the first field out of range, its value and the rule.
void validate(const EvoStickOptions& options);

struct EvoStickResult {
  NeuralNetwork best;
  int best_id = 0;
  double best_mean_cost = 0.0;  ///< over the last generation's seeds
  int generations = 0;          ///< generations evaluated
  std::int64_t evaluations_used = 0;
  std::int64_t budget = 0;
  std::string stop_reason;
  bool stopped_by_callback = false;

  std::vector<NetworkEvaluationRecord> log;
  std::vector<GenerationSummary> summaries;
  std::vector<IndividualRecord> individuals;
  /// The last evaluated generation, best first, with its ids.
  std::vector<NeuralNetwork> final_population;
  std::vector<int> final_ids;

  /// One line: generations, evaluations, best and why the run stopped.
  std::string brief_report() const;
  /// brief_report() and one line per generation.
  std::string full_report() const;
};

/// Runs EvoStick. Throws core::UsageError on invalid options or an evaluator returning the
/// wrong number of costs or a non-finite cost; lets the evaluator's and the callback's
/// exceptions through.
EvoStickResult evostick(const EvoStickOptions& options, const NetworkEvaluator& evaluate,
                        const EvoStickProgressCallback& progress = {});

/// Resumes a run from the evaluations it already made: serves the cost of any evaluation found
/// in `log` (matched by individual id and seed, which name one simulation within a run) and
/// sends the others, in one batch in their order, to `live`. Running evostick again with the
/// same options and this evaluator reproduces the interrupted run, then carries on. The log may
/// come from a result or from the caller's own journal of completed evaluations in any order,
/// partial batches included.
class NetworkReplayEvaluator {
 public:
  /// Throws core::UsageError if `log` holds the same evaluation twice with different costs.
  NetworkReplayEvaluator(const std::vector<NetworkEvaluationRecord>& log, NetworkEvaluator live);

  std::vector<double> operator()(const std::vector<NetworkEvaluation>& batch);
  /// A NetworkEvaluator that forwards to this object, which must outlive it.
  NetworkEvaluator evaluator();

  std::int64_t replayed() const { return replayed_; }
  std::int64_t evaluated_live() const { return live_count_; }
  /// Logged evaluations the run has not asked for (yet); 0 after a faithful resume.
  std::int64_t unused() const { return static_cast<std::int64_t>(cache_.size()) - served_; }
  /// Those evaluations, as (individual id, seed).
  std::vector<std::pair<int, std::uint64_t>> unused_keys() const;

 private:
  struct Logged {
    double cost = 0.0;
    bool served = false;
  };
  std::map<std::pair<int, std::uint64_t>, Logged> cache_;
  NetworkEvaluator live_;
  std::int64_t replayed_ = 0;
  std::int64_t served_ = 0;  // distinct logged evaluations served at least once
  std::int64_t live_count_ = 0;
};

}  // namespace habanero::automode
