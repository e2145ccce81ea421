#pragma once
// Elitist Iterated F-race as irace 3.5 does it (docs/original.md §7; López-Ibáñez et al., "The irace
// package", Operations Research Perspectives 3, 2016, and irace's R/irace.R, R/race.R,
// R/model.R, R/generation.R), over any ParamSpace, with the target runs delegated to the
// caller in batches.
//
// What is irace 3.5's, with its defaults (IteratedRaceOptions):
// - N_iter = floor(2 + log2(N_param)) iterations and races stop at floor(2 + log2(N_param))
//   survivors, N_param = the tuned (non-fixed) parameters; more iterations follow while budget
//   is left (irace raises N_iter to the current iteration when it was not given).
// - Iteration i gets B_i = floor(B_left / (N_iter − i + 1)) evaluations and races
//   N_i = min(floor((B_i + E·T_old) / max(μ + T_each·min(5, i), T_old + T_new)), 1024)
//   configurations, μ = max(mu, firstTest), E the elites, T_old the instances seen so far and
//   T_new = elitistNewInstances: irace 3.5's computeNbConfigurations, which credits the elites'
//   earlier results. In iteration 1 (E = T_old = 0) this is docs/original.md §7's
//   floor(B_i / (μ + min(5, i))); CandidateCountRule::kReferenceSummary applies that simpler
//   form in every iteration.
// - irace's stops before a race: fewer than min_survival + 1 configurations, no room for a new
//   one beside the elites, or not enough budget to take every configuration to the first test.
//   A budget below irace's computeMinimumBudget is rejected up front, as irace does.
// - A race runs instances one at a time: every alive configuration that lacks a result on the
//   instance is run on it (one batch). Instance order: T_new new instances, then the instances
//   seen before in random order (irace's sampleInstances), then further new ones. Elites bring
//   their earlier results and are not run again where they have one; they cannot be eliminated
//   before the race has passed every instance they had seen. From instance firstTest = 5 on,
//   after every instance (eachTest = 1), the alive configurations are compared: Friedman test
//   (p < 1 − confidence = 0.05) and Conover's post-hoc against the best, or, with two left, the
//   Wilcoxon test (race_stats.h). A race stops, once past the first test and once every
//   instance seen before has a result for some alive configuration, when at most min_survival
//   are alive, when the next instance would exceed the iteration's budget, or when
//   elitistLimit = 2 consecutive tests after the elites' protection ended eliminated nothing.
// - Elites: the best min(alive, min_survival) of the race by irace's overall ranking (more
//   instances first, then Friedman rank sums), duplicates removed.
// - Sampling: iteration 1 uniform. Later, each new configuration picks a parent elite of rank r
//   with weight (E − r + 1) / (E (E + 1) / 2) and samples its parameters in dependency order:
//   numeric ones from a normal truncated to the domain (Robert 1995), centred on the parent's
//   value (the last value its model saw if the parent has none, uniform if neither), with the
//   parent's standard deviation, which starts at half the range and is multiplied each
//   iteration by (1/N_new)^(1/N_param); integers are sampled on [lower, upper + 1) around
//   value + 0.5 and floored. Categorical ones from the parent's probability vector, updated each
//   iteration p ← p (1 − (i−1)/N_iter), p[parent's value] += (i−1)/N_iter, then (elitist irace)
//   capped at 0.2^(1/N_param) and renormalised. A new elite inherits its parent's model. The
//   standard deviation of a dependent domain is kept relative to the domain's current width.
// - Soft restart (irace's default criterion): when two of the race's configurations (elites and
//   new ones) agree on every categorical parameter and on which parameters are active, and every
//   numeric parameter differs by at most soft_restart_threshold (10^−digits = 1e-4) of its range,
//   the models of their elites (of a new configuration's parent) are flattened,
//   p ← 0.9 p + 0.1 max(p) renormalised and sd ← min(sd·N_new^(2/N_param),
//   sd_0·(1/N_new)^(1/N_param)), and the new configurations are sampled again (once).
//
// Where this implementation departs from irace, on purpose:
// - The budget is never exceeded. irace 3.5 checks it only after the first test, and then only
//   once every earlier instance has an alive result; its pre-race check counts one instance
//   per elite, so elites catching up on earlier instances they lack could overrun an
//   iteration's budget. Here the race also stops before any instance whose batch would exceed
//   the iteration's budget (a guard that the tests' scenarios never reach). Every other stop is
//   irace's.
// - Randomness comes from core::RandomStream sub-streams of the seed ("iterated_race/sampling",
//   ".../instance_order", ".../instances"), not R's Mersenne Twister, so runs are reproducible
//   here but not number-for-number with R.
// - Costs must be finite: irace's immediate rejection of Inf results is not provided; a
//   non-finite cost is an error naming the evaluation.
// - Only the elitist race (irace's default) is implemented; there is no capping.
//
// Determinism and resumption: the run consumes random numbers and evaluation results in a fixed
// order and depends on nothing else, so a given seed, options and costs give the same run,
// whatever order or thread the caller evaluates a batch in (results are matched by index), and
// a run can be resumed by replaying the costs it already obtained (ReplayEvaluator).
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "design/param_space.h"
#include "core/random.h"

namespace habanero::automode {

/// One target run the race asks for.
struct Evaluation {
  int config_id = 0;
  std::uint64_t instance_seed = 0;
  /// 0-based position of the instance in the run's sequence of instances.
  int instance = 0;
  /// The configuration with this id; valid for the duration of the evaluator call only.
  const Configuration* configuration = nullptr;
};

/// Runs a batch and returns one cost per evaluation, in the batch's order, lower is better.
/// May run the batch in any order, on threads or MPI ranks; may throw (e.g. core::Interrupted)
/// to abandon the run, which can then be resumed (ReplayEvaluator).
using Evaluator = std::function<std::vector<double>(const std::vector<Evaluation>& batch)>;

/// One evaluation the run made, in the order it asked for them.
struct EvaluationRecord {
  int iteration = 0;
  int config_id = 0;
  int instance = 0;
  std::uint64_t instance_seed = 0;
  double cost = 0.0;

  friend bool operator==(const EvaluationRecord&, const EvaluationRecord&) = default;
};

/// Every configuration the run raced, by id (ids start at 1, in sampling order).
struct CandidateRecord {
  int id = 0;
  int parent_id = 0;  ///< the elite it was sampled around; 0 for uniform samples
  int iteration = 0;  ///< the iteration that sampled it
  Configuration configuration;

  friend bool operator==(const CandidateRecord&, const CandidateRecord&) = default;
};

struct IterationSummary {
  int iteration = 0;
  int planned_iterations = 0;  ///< N_iter when the iteration started
  std::int64_t budget = 0;     ///< B_i
  int configurations = 0;      ///< N_i
  int elites_in = 0;           ///< elites carried into the race
  int new_configurations = 0;
  bool soft_restart = false;
  int instances = 0;                   ///< instances the race reached
  std::int64_t evaluations = 0;        ///< used by this race
  std::int64_t evaluations_total = 0;  ///< used so far by the run
  int alive = 0;                       ///< configurations alive when the race stopped
  /// Alive configurations after each instance of the race (irace's "Alive" column).
  std::vector<int> alive_by_instance;
  std::vector<int> elite_ids;  ///< elites out of the race, best first
  int best_id = 0;
  double best_mean_cost = 0.0;  ///< over every instance the best was run on
  int best_instances = 0;
  std::string race_stop;  ///< why the race stopped

  friend bool operator==(const IterationSummary&, const IterationSummary&) = default;
};

/// Reported after every instance of every race.
struct Progress {
  int iteration = 0;
  int instance_in_race = 0;  ///< 1-based
  std::int64_t evaluations_used = 0;
  std::int64_t budget = 0;
  int alive = 0;
  int best_id = 0;  ///< the race's current best (smallest Friedman rank sum)
  const Configuration* best = nullptr;
  double best_mean_cost = 0.0;  ///< over the instances of this race so far
};

/// Returns false to stop the run: the current race ends after this instance, its elites are
/// extracted and the run returns (stop_reason says so). Resume it with ReplayEvaluator.
using ProgressCallback = std::function<bool(const Progress&)>;

enum class CandidateCountRule {
  kIrace35,           ///< irace 3.5's computeNbConfigurations (see the file comment)
  kReferenceSummary,  ///< min(floor(B_i / (μ + T_each·min(5, i))), max_configurations)
};

struct IteratedRaceOptions {
  /// Total evaluations (target runs), never exceeded. Required.
  std::int64_t max_experiments = 0;
  std::uint64_t seed = 1;
  /// 0: floor(2 + log2(N_param)).
  int iterations = 0;
  /// Race survivors at which a race stops; 0: floor(2 + log2(N_param)).
  int min_survival = 0;
  int mu = 5;
  int first_test = 5;
  int each_test = 1;
  /// Statistical confidence of the elimination tests.
  double confidence = 0.95;
  int elitist_new_instances = 1;
  /// Consecutive tests without elimination that stop a race; 0 disables.
  int elitist_limit = 2;
  int max_configurations = 1024;
  /// Visit the instances seen before in random order (irace's sampleInstances).
  bool sample_instances = true;
  bool soft_restart = true;
  /// Relative distance under which two numeric values count as equal for the soft restart.
  double soft_restart_threshold = 1e-4;
  CandidateCountRule candidate_count = CandidateCountRule::kIrace35;
};

/// Throws core::UsageError naming the first field out of range, its value and the rule.
void validate(const IteratedRaceOptions& options);

/// irace 3.5's computeMinimumBudget for these options and a space with `variable_count` tuned
/// parameters: (min_survival + 1) · N_iter · T, with T the instances of the longest race
/// (μ + T_each + (N_iter − 1)·max(T_each, T_new) up to 5 iterations, else
/// μ + T_each + (N_iter − 5)·T_new + 5·max(T_each, T_new)).
std::int64_t minimum_budget(const IteratedRaceOptions& options, int variable_count);

struct IteratedRaceResult {
  /// Elites of the last race, best first.
  std::vector<int> elite_ids;
  int best_id = 0;
  Configuration best;
  double best_mean_cost = 0.0;  ///< over every instance the best was run on
  int best_instances = 0;
  std::int64_t evaluations_used = 0;
  std::int64_t budget = 0;
  std::string stop_reason;
  bool stopped_by_callback = false;

  std::vector<EvaluationRecord> log;
  std::vector<IterationSummary> iterations;
  std::vector<CandidateRecord> candidates;

  /// One line: iterations, evaluations, best and why the run stopped.
  std::string brief_report() const;
  /// brief_report() and one line per iteration.
  std::string full_report() const;
};

/// Runs Iterated F-race. Throws core::UsageError on invalid options, a budget below
/// minimum_budget(), or an evaluator returning the wrong number of costs or a non-finite cost;
/// lets the evaluator's and the callback's exceptions through.
IteratedRaceResult iterated_race(const ParamSpace& space, const IteratedRaceOptions& options,
                                 const Evaluator& evaluate, const ProgressCallback& progress = {});

/// Resumes a run from the evaluations it already made: serves the cost of any evaluation found
/// in `log` (matched by configuration id and instance seed, which identify an evaluation within
/// a run) and sends the others, in one batch in their order, to `live`. Running iterated_race
/// again with the same space, options and this evaluator reproduces the interrupted run, then
/// carries on. The log may come from a result or from the caller's own record of completed
/// evaluations in any order, partial batches included.
class ReplayEvaluator {
 public:
  /// Throws core::UsageError if `log` holds the same evaluation twice with different costs.
  ReplayEvaluator(const std::vector<EvaluationRecord>& log, Evaluator live);

  std::vector<double> operator()(const std::vector<Evaluation>& batch);
  /// An Evaluator that forwards to this object, which must outlive it.
  Evaluator evaluator();

  std::int64_t replayed() const { return replayed_; }
  std::int64_t evaluated_live() const { return live_count_; }
  /// Logged evaluations the run has not asked for (yet); 0 after a faithful resume.
  std::int64_t unused() const { return static_cast<std::int64_t>(cache_.size()) - served_; }
  /// Those evaluations, as (configuration id, instance seed).
  std::vector<std::pair<int, std::uint64_t>> unused_keys() const;

 private:
  struct Logged {
    double cost = 0.0;
    bool served = false;
  };
  std::map<std::pair<int, std::uint64_t>, Logged> cache_;
  Evaluator live_;
  std::int64_t replayed_ = 0;
  std::int64_t served_ = 0;  // distinct logged evaluations served at least once
  std::int64_t live_count_ = 0;
};

/// A draw from the normal distribution N(mean, sd²) truncated to [lower, upper], by Robert's
/// (1995) rejection samplers, as irace's rtnorm chooses them. Requires lower <= upper; returns
/// `mean` clamped to the interval when sd is (numerically) zero. Exposed for tests.
double sample_truncated_normal(core::RandomStream& random, double mean, double sd, double lower,
                               double upper);

}  // namespace habanero::automode
