#include "design/iterated_race.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/format.h"
#include "design/race_stats.h"
#include "design/replay.h"

namespace habanero::automode {
namespace {

using core::UsageError;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// irace's model starts every numeric standard deviation at half the range (init.model.numeric).
constexpr double kInitialRelativeSd = 0.5;

std::string number(double v) { return core::shortest_number(v); }

[[noreturn]] void fail_option(const std::string& field, const std::string& value,
                              const std::string& rule) {
  throw UsageError("iterated race: " + field + " = " + value + " " + rule);
}

// floor(2 + log2(n)): irace's computeNbIterations and computeTerminationOfRace.
int two_plus_log2(int n) {
  return static_cast<int>(std::floor(2.0 + std::log2(static_cast<double>(n))));
}

std::int64_t round_up_to_multiple(std::int64_t x, std::int64_t d) { return (x + d - 1) / d * d; }

double round_to_digits(double v, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(v * scale) / scale;
}

// Index drawn with probability proportional to `weights` (irace: sample.int(prob = weights)).
std::size_t weighted_choice(core::RandomStream& random, const std::vector<double>& weights) {
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  const double u = random.uniform() * total;
  double cumulative = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    cumulative += weights[i];
    if (u < cumulative) return i;
  }
  return weights.size() - 1;
}

// Per-parameter sampling model of one elite (irace's model list entry).
struct ParamModel {
  std::vector<double> probabilities;        // categorical
  double relative_sd = kInitialRelativeSd;  // numeric: sd / current domain width
  std::optional<double> last_value;         // numeric: last value seen (irace's model[2])
};
using EliteModel = std::vector<ParamModel>;

// The state of one race (irace's race() locals).
struct Race {
  std::vector<int> ids;                   // columns: candidate ids, elites first
  std::vector<int> instance_order;        // instance of the first rows; beyond: instance = row
  std::vector<std::vector<double>> rows;  // rows[task][column], NaN when not run
  std::vector<bool> alive;
  std::vector<int> is_elite;  // instances seen before still to be visited (irace's is.elite)
  int new_instances = 0;
  int past_instances = 0;

  int columns() const { return static_cast<int>(ids.size()); }
  int instance_of(int row) const {
    return row < static_cast<int>(instance_order.size()) ? instance_order[row] : row;
  }
  std::vector<int> alive_columns() const {
    std::vector<int> out;
    for (int c = 0; c < columns(); ++c) {
      if (alive[c]) out.push_back(c);
    }
    return out;
  }
  // Some elite still has instances seen before to visit.
  bool any_protected() const {
    return std::any_of(is_elite.begin(), is_elite.end(), [](int e) { return e > 0; });
  }
  // irace's all_elite_instances_evaluated: every instance seen before has a result for some
  // alive configuration (rows new_instances .. new_instances + past_instances - 1).
  bool all_seen_evaluated() const {
    for (int t = new_instances; t < new_instances + past_instances; ++t) {
      bool any = false;
      for (int c = 0; c < columns() && !any; ++c) any = alive[c] && !std::isnan(rows[t][c]);
      if (!any) return false;
    }
    return true;
  }
};

class Runner {
 public:
  Runner(const ParamSpace& space, const IteratedRaceOptions& options, const Evaluator& evaluate,
         const ProgressCallback& progress)
      : space_(space),
        options_(options),
        evaluate_(evaluate),
        progress_(progress),
        sampling_(options.seed, "iterated_race/sampling"),
        instance_order_(options.seed, "iterated_race/instance_order"),
        instance_base_(core::RandomStream(options.seed, "iterated_race/instances").next_u64()) {}

  IteratedRaceResult run();

 private:
  std::uint64_t instance_seed(int instance) const {
    // SplitMix64 is a bijection, so distinct instances never share a seed.
    return core::splitmix64(instance_base_ + static_cast<std::uint64_t>(instance));
  }
  const Configuration& config(int id) const { return candidates_[id - 1].configuration; }
  std::optional<double> result(int id, int instance) const;

  int add_candidate(Configuration c, int parent, int iteration);
  std::vector<Configuration> sample_from_model(int count, std::vector<int>& parents);
  Configuration sample_one(const EliteModel& model, const Configuration& parent);
  double sample_numeric(int param, const Configuration& partial, const ParamModel& model,
                        const std::optional<double>& parent_value);
  void initialise_model();
  void update_model(int iteration, int planned_iterations, int new_count);
  bool soft_restart(const std::vector<Configuration>& race_configs,
                    const std::vector<int>& race_parents, const std::vector<int>& race_ids,
                    int new_count);

  struct RaceOutcome {
    std::vector<int> ranked_alive;  // ids, best first
    std::vector<int> alive_by_instance;
    int instances = 0;
    std::int64_t evaluations = 0;
    std::string stop;
  };
  RaceOutcome race(int iteration, const std::vector<int>& ids, int elites,
                   std::int64_t max_experiments, std::int64_t remaining_total);
  Race start_race(const std::vector<int>& ids, int elites);
  struct RaceCounters {
    std::int64_t used = 0;  // evaluations of this race
    int no_elimination = 0;
    std::int64_t max_tasks = 0;
    std::int64_t max_experiments = 0;
  };
  std::string stop_reason(const Race& r, int task, int n_alive, std::int64_t n_exe,
                          const RaceCounters& n) const;
  int test_and_eliminate(Race& r, const std::vector<int>& which_alive, int task, bool elitist);
  bool report_progress(const Race& r, int iteration, int task, int best_column, int alive_now);
  RaceOutcome rank_survivors(const Race& r, RaceOutcome outcome) const;
  std::vector<double> run_batch(int iteration, int instance, const std::vector<int>& ids);
  std::vector<double> overall_ranks(const Race& r, const std::vector<int>& columns) const;
  std::vector<int> extract_elites(const std::vector<int>& ranked_alive, int count) const;
  double mean_cost(int id, int* instances) const;

  const ParamSpace& space_;
  const IteratedRaceOptions& options_;
  const Evaluator& evaluate_;
  const ProgressCallback& progress_;
  core::RandomStream sampling_;
  core::RandomStream instance_order_;
  std::uint64_t instance_base_;

  int variable_count_ = 0;
  int min_survival_ = 0;
  std::int64_t used_ = 0;
  int instances_seen_ = 0;
  std::vector<CandidateRecord> candidates_;
  std::map<int, std::map<int, double>> results_;  // id → instance → cost
  std::vector<EvaluationRecord> log_;
  std::vector<int> elites_;
  std::map<int, EliteModel> model_;
  bool stop_requested_ = false;
};

std::optional<double> Runner::result(int id, int instance) const {
  const auto c = results_.find(id);
  if (c == results_.end()) return std::nullopt;
  const auto r = c->second.find(instance);
  if (r == c->second.end()) return std::nullopt;
  return r->second;
}

int Runner::add_candidate(Configuration c, int parent, int iteration) {
  CandidateRecord record;
  record.id = static_cast<int>(candidates_.size()) + 1;
  record.parent_id = parent;
  record.iteration = iteration;
  record.configuration = std::move(c);
  candidates_.push_back(std::move(record));
  return candidates_.back().id;
}

double Runner::mean_cost(int id, int* instances) const {
  const auto c = results_.find(id);
  if (c == results_.end() || c->second.empty()) {
    if (instances) *instances = 0;
    return kNaN;
  }
  double sum = 0.0;
  for (const auto& [instance, cost] : c->second) sum += cost;
  if (instances) *instances = static_cast<int>(c->second.size());
  return sum / static_cast<double>(c->second.size());
}

// ---------------------------------------------------------------------------------------------
// Model (irace's R/model.R).

void Runner::initialise_model() {
  model_.clear();
  for (int id : elites_) {
    EliteModel m(space_.params().size());
    for (int p = 0; p < space_.size(); ++p) {
      const ParamDef& def = space_.param(p);
      if (def.is_fixed()) continue;
      if (def.type == ParamType::kCategorical) {
        m[p].probabilities.assign(def.values.size(), 1.0 / static_cast<double>(def.values.size()));
      } else {
        m[p].relative_sd = kInitialRelativeSd;
        m[p].last_value = config(id).values[p];
      }
    }
    model_[id] = std::move(m);
  }
}

void Runner::update_model(int iteration, int planned_iterations, int new_count) {
  const double shift = static_cast<double>(iteration - 1) / static_cast<double>(planned_iterations);
  const double sd_factor =
      std::pow(1.0 / static_cast<double>(new_count), 1.0 / static_cast<double>(variable_count_));
  const double max_probability = std::pow(0.2, 1.0 / static_cast<double>(variable_count_));
  std::map<int, EliteModel> updated;
  for (int id : elites_) {
    EliteModel m;
    const auto own = model_.find(id);
    const Configuration& c = config(id);
    if (own != model_.end()) {
      m = own->second;
    } else {
      // A new elite starts from its parent's model, with its own values.
      m = model_.at(candidates_[id - 1].parent_id);
      for (int p = 0; p < space_.size(); ++p) {
        if (space_.param(p).is_numeric() && c.values[p]) m[p].last_value = c.values[p];
      }
    }
    for (int p = 0; p < space_.size(); ++p) {
      const ParamDef& def = space_.param(p);
      if (def.is_fixed()) continue;
      if (def.type != ParamType::kCategorical) {
        m[p].relative_sd *= sd_factor;
        continue;
      }
      if (!c.values[p]) continue;
      std::vector<double>& prob = m[p].probabilities;
      for (double& x : prob) x *= 1.0 - shift;
      const auto at = std::find(def.values.begin(), def.values.end(), *c.values[p]);
      prob[at - def.values.begin()] += shift;
      // Elitist irace keeps every value possible: no probability above 0.2^(1/N_param).
      double sum = std::accumulate(prob.begin(), prob.end(), 0.0);
      for (double& x : prob) x = std::min(x / sum, max_probability);
      sum = std::accumulate(prob.begin(), prob.end(), 0.0);
      for (double& x : prob) x /= sum;
    }
    updated[id] = std::move(m);
  }
  model_ = std::move(updated);
}

double Runner::sample_numeric(int param, const Configuration& partial, const ParamModel& model,
                              const std::optional<double>& parent_value) {
  const ParamDef& def = space_.param(param);
  const auto [lower, upper] = space_.domain(param, partial);
  const std::optional<double> mean = parent_value ? parent_value : model.last_value;
  if (def.type == ParamType::kInteger) {
    if (!mean) {
      return lower +
             static_cast<double>(sampling_.below(static_cast<std::uint64_t>(upper - lower) + 1));
    }
    const double sd = (upper - lower) * model.relative_sd;
    if (sd < std::numeric_limits<double>::epsilon()) return lower;
    // Sampling [lower, upper + 1) around value + 0.5 and flooring gives every integer the same
    // share of the line (irace's sample_i_norm).
    const double x = sample_truncated_normal(sampling_, *mean + 0.5, sd, lower, upper + 1.0);
    return std::min(upper, std::floor(x));
  }
  if (!mean)
    return std::clamp(round_to_digits(sampling_.uniform(lower, upper), def.digits), lower, upper);
  const double sd = (upper - lower) * model.relative_sd;
  if (sd < std::numeric_limits<double>::epsilon()) return lower;
  const double x = sample_truncated_normal(sampling_, *mean, sd, lower, upper);
  return std::clamp(round_to_digits(x, def.digits), lower, upper);
}

Configuration Runner::sample_one(const EliteModel& model, const Configuration& parent) {
  Configuration c;
  c.values.assign(space_.params().size(), std::nullopt);
  for (int p = 0; p < space_.size(); ++p) {
    if (!space_.active(p, c)) continue;
    const ParamDef& def = space_.param(p);
    if (def.is_fixed()) {
      c.values[p] = def.values.front();
    } else if (def.type == ParamType::kCategorical) {
      c.values[p] = def.values[weighted_choice(sampling_, model[p].probabilities)];
    } else {
      c.values[p] = sample_numeric(p, c, model[p], parent.values[p]);
    }
  }
  return c;
}

std::vector<Configuration> Runner::sample_from_model(int count, std::vector<int>& parents) {
  const double e = static_cast<double>(elites_.size());
  std::vector<double> weights;
  for (std::size_t r = 1; r <= elites_.size(); ++r) {
    weights.push_back((e - static_cast<double>(r) + 1.0) / (e * (e + 1.0) / 2.0));
  }
  std::vector<Configuration> out;
  parents.clear();
  for (int n = 0; n < count; ++n) {
    const int parent = elites_[weighted_choice(sampling_, weights)];
    out.push_back(sample_one(model_.at(parent), config(parent)));
    parents.push_back(parent);
  }
  return out;
}

// irace's similarConfigurations + restartConfigurations. Returns whether it restarted.
bool Runner::soft_restart(const std::vector<Configuration>& race_configs,
                          const std::vector<int>& race_parents, const std::vector<int>& race_ids,
                          int new_count) {
  const std::size_t n = race_configs.size();
  // Group by the categorical values and the pattern of active numeric parameters; only
  // configurations in the same group can be similar.
  const auto key = [&](std::size_t i) {
    std::vector<double> k;
    for (int p = 0; p < space_.size(); ++p) {
      const ParamDef& def = space_.param(p);
      if (def.is_fixed()) continue;
      const std::optional<double>& v = race_configs[i].values[p];
      if (def.type == ParamType::kCategorical) {
        k.push_back(v ? *v : -std::numeric_limits<double>::infinity());
      } else {
        k.push_back(v ? 1.0 : 0.0);
      }
    }
    return k;
  };
  std::vector<std::vector<double>> keys(n);
  for (std::size_t i = 0; i < n; ++i) keys[i] = key(i);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return keys[a] < keys[b]; });
  std::vector<bool> similar(n, false);
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin + 1;
    while (end < n && keys[order[end]] == keys[order[begin]]) ++end;
    for (std::size_t a = begin; a < end; ++a) {
      for (std::size_t b = a + 1; b < end; ++b) {
        bool close = true;
        for (int p = 0; p < space_.size() && close; ++p) {
          const ParamDef& def = space_.param(p);
          if (def.is_fixed() || !def.is_numeric()) continue;
          const std::optional<double>& x = race_configs[order[a]].values[p];
          const std::optional<double>& y = race_configs[order[b]].values[p];
          if (!x) continue;  // same activity pattern: both inactive
          const double range = space_.nominal_range(p);
          const double d = range > 0.0 ? std::abs(*x - *y) / range : std::abs(*x - *y);
          close = d <= options_.soft_restart_threshold;
        }
        if (close) similar[order[a]] = similar[order[b]] = true;
      }
    }
    begin = end;
  }
  std::vector<int> restart;
  for (std::size_t i = 0; i < n; ++i) {
    if (!similar[i]) continue;
    // A new configuration has no model of its own: its parent's is restarted.
    const int id = model_.count(race_ids[i]) ? race_ids[i] : race_parents[i];
    if (std::find(restart.begin(), restart.end(), id) == restart.end()) restart.push_back(id);
  }
  if (restart.empty()) return false;
  const double nv = static_cast<double>(variable_count_);
  const double nn = static_cast<double>(new_count);
  for (int id : restart) {
    EliteModel& m = model_.at(id);
    for (int p = 0; p < space_.size(); ++p) {
      const ParamDef& def = space_.param(p);
      if (def.is_fixed()) continue;
      if (def.type == ParamType::kCategorical) {
        std::vector<double>& prob = m[p].probabilities;
        const double top = *std::max_element(prob.begin(), prob.end());
        for (double& x : prob) x = 0.9 * x + 0.1 * top;
        const double sum = std::accumulate(prob.begin(), prob.end(), 0.0);
        for (double& x : prob) x /= sum;
      } else {
        // Back to where the standard deviation was about two iterations earlier, at most to
        // its second-iteration value.
        m[p].relative_sd = std::min(m[p].relative_sd * std::pow(nn, 2.0 / nv),
                                    kInitialRelativeSd * std::pow(1.0 / nn, 1.0 / nv));
      }
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Racing (irace's R/race.R).

std::vector<double> Runner::run_batch(int iteration, int instance, const std::vector<int>& ids) {
  std::vector<Evaluation> batch;
  batch.reserve(ids.size());
  const std::uint64_t seed = instance_seed(instance);
  for (int id : ids) batch.push_back({id, seed, instance, &config(id)});
  std::vector<double> costs = evaluate_(batch);
  if (costs.size() != batch.size()) {
    throw UsageError("iterated race: the evaluator returned " + std::to_string(costs.size()) +
                     " costs for a batch of " + std::to_string(batch.size()));
  }
  for (std::size_t i = 0; i < batch.size(); ++i) {
    if (!std::isfinite(costs[i])) {
      throw UsageError("iterated race: the evaluator returned cost " + number(costs[i]) +
                       " for configuration " + std::to_string(batch[i].config_id) +
                       " on instance " + std::to_string(instance) + " (seed " +
                       std::to_string(seed) + "); costs must be finite");
    }
  }
  for (std::size_t i = 0; i < batch.size(); ++i) {
    results_[ids[i]][instance] = costs[i];
    log_.push_back({iteration, ids[i], instance, seed, costs[i]});
  }
  used_ += static_cast<std::int64_t>(batch.size());
  instances_seen_ = std::max(instances_seen_, instance + 1);
  return costs;
}

// irace's overall.ranks: configurations run on more instances rank first; among those run on
// the same number, by Friedman rank sums over the instances they all have.
std::vector<double> Runner::overall_ranks(const Race& r, const std::vector<int>& columns) const {
  std::vector<int> counts(columns.size(), 0);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    for (const auto& row : r.rows) counts[c] += std::isnan(row[columns[c]]) ? 0 : 1;
  }
  std::vector<int> distinct = counts;
  std::sort(distinct.begin(), distinct.end(), std::greater<>());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::vector<double> ranks(columns.size(), 0.0);
  double last = 0.0;
  for (int k : distinct) {
    std::vector<std::size_t> group;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (counts[c] == k) group.push_back(c);
    }
    std::vector<double> sums(group.size(), 1.0);
    if (group.size() > 1) {
      std::fill(sums.begin(), sums.end(), 0.0);
      for (const auto& row : r.rows) {
        std::vector<double> block;
        for (std::size_t g : group) block.push_back(row[columns[g]]);
        if (std::any_of(block.begin(), block.end(), [](double v) { return std::isnan(v); })) {
          continue;
        }
        const std::vector<double> rk = average_ranks(block);
        for (std::size_t g = 0; g < group.size(); ++g) sums[g] += rk[g];
      }
    }
    double top = last;
    for (std::size_t g = 0; g < group.size(); ++g) {
      ranks[group[g]] = sums[g] + last;
      top = std::max(top, ranks[group[g]]);
    }
    last = top;
  }
  return ranks;
}

// A race's table at its start. Instance order (irace's elitrace.init.instances): new instances,
// the ones seen before in random order, then further new ones (instance index = row beyond the
// first ones); the elites bring their earlier results.
Race Runner::start_race(const std::vector<int>& ids, int elites) {
  const int k = static_cast<int>(ids.size());
  Race r;
  r.ids = ids;
  r.alive.assign(k, true);
  r.is_elite.assign(k, 0);
  if (elites == 0) return r;
  r.new_instances = options_.elitist_new_instances;
  r.past_instances = instances_seen_;
  for (int t = 0; t < r.new_instances; ++t) r.instance_order.push_back(instances_seen_ + t);
  std::vector<int> past(instances_seen_);
  std::iota(past.begin(), past.end(), 0);
  if (options_.sample_instances) {
    for (int i = static_cast<int>(past.size()) - 1; i > 0; --i) {
      const auto j = static_cast<int>(instance_order_.below(static_cast<std::uint64_t>(i) + 1));
      std::swap(past[i], past[j]);
    }
  }
  r.instance_order.insert(r.instance_order.end(), past.begin(), past.end());
  r.rows.assign(r.instance_order.size(), std::vector<double>(k, kNaN));
  for (std::size_t t = 0; t < r.instance_order.size(); ++t) {
    for (int c = 0; c < elites; ++c) {
      const std::optional<double> v = result(ids[c], r.instance_order[t]);
      if (v) {
        r.rows[t][c] = *v;
        ++r.is_elite[c];
      }
    }
  }
  return r;
}

// Why the race ends before running task `task`, or empty to go on.
std::string Runner::stop_reason(const Race& r, int task, int n_alive, std::int64_t n_exe,
                                const RaceCounters& n) const {
  if (task > options_.first_test) {
    if (n_alive <= min_survival_ && r.all_seen_evaluated()) {
      return "alive configurations (" + std::to_string(n_alive) + ") <= minimum survivors (" +
             std::to_string(min_survival_) + ")";
    }
    if ((task - 1) % options_.each_test == 0 &&
        n.used + n_exe * options_.each_test > n.max_experiments && r.all_seen_evaluated()) {
      return "evaluations for the next test (" +
             std::to_string(n.used + n_exe * options_.each_test) + ") > budget (" +
             std::to_string(n.max_experiments) + ")";
    }
  }
  if (options_.elitist_limit != 0 && n.no_elimination >= options_.elitist_limit &&
      r.all_seen_evaluated()) {
    return "tests without elimination (" + std::to_string(n.no_elimination) +
           ") >= elitist limit (" + std::to_string(options_.elitist_limit) + ")";
  }
  // The departure from irace: never overrun the budget, not even before the first test.
  if (n.used + n_exe > n.max_experiments) {
    return "evaluations for the next instance (" + std::to_string(n.used + n_exe) + ") > budget (" +
           std::to_string(n.max_experiments) + ")";
  }
  return {};
}

// After task `task`'s results: the elimination test when one is due (elites still protected
// stay), and the race's best column: the smallest Friedman rank sum among the configurations
// alive before the test.
int Runner::test_and_eliminate(Race& r, const std::vector<int>& which_alive, int task,
                               bool elitist) {
  const int n_alive = static_cast<int>(which_alive.size());
  CostTable table(static_cast<std::size_t>(task), std::vector<double>(which_alive.size()));
  for (int row = 0; row < task; ++row) {
    for (std::size_t a = 0; a < which_alive.size(); ++a) {
      table[row][a] = r.rows[row][which_alive[a]];
    }
  }
  std::vector<bool> alive_after = r.alive;
  if (task >= options_.first_test && task % options_.each_test == 0 && n_alive > 1) {
    const RaceTestResult test = race_elimination_test(table, options_.confidence);
    for (std::size_t a = 0; a < which_alive.size(); ++a) {
      alive_after[which_alive[a]] = test.survivors[a];
    }
  }
  if (elitist) {
    for (int c = 0; c < r.columns(); ++c) alive_after[c] = alive_after[c] || r.is_elite[c] > 0;
  }
  r.alive = alive_after;
  int best_column = which_alive.front();
  if (which_alive.size() > 1) {
    std::vector<double> sums(which_alive.size(), 0.0);
    for (const auto& block : table) {
      const std::vector<double> rk = average_ranks(block);
      for (std::size_t a = 0; a < rk.size(); ++a) sums[a] += rk[a];
    }
    best_column = which_alive[std::min_element(sums.begin(), sums.end()) - sums.begin()];
  }
  return best_column;
}

// The progress callback after a task; false when it asks to stop.
bool Runner::report_progress(const Race& r, int iteration, int task, int best_column,
                             int alive_now) {
  if (!progress_) return true;
  double sum = 0.0;
  for (int row = 0; row < task; ++row) sum += r.rows[row][best_column];
  Progress p;
  p.iteration = iteration;
  p.instance_in_race = task;
  p.evaluations_used = used_;
  p.budget = options_.max_experiments;
  p.alive = alive_now;
  p.best_id = r.ids[best_column];
  p.best = &config(r.ids[best_column]);
  p.best_mean_cost = sum / static_cast<double>(task);
  return progress_(p);
}

// The survivors, best first by overall rank.
Runner::RaceOutcome Runner::rank_survivors(const Race& r, RaceOutcome outcome) const {
  const std::vector<int> alive_columns = r.alive_columns();
  const std::vector<double> ranks = overall_ranks(r, alive_columns);
  std::vector<std::size_t> order(alive_columns.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Stable: equal ranks keep the race's order (elites first), as R's order() does.
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return ranks[a] < ranks[b]; });
  for (std::size_t o : order) outcome.ranked_alive.push_back(r.ids[alive_columns[o]]);
  return outcome;
}

Runner::RaceOutcome Runner::race(int iteration, const std::vector<int>& ids, int elites,
                                 std::int64_t max_experiments, std::int64_t remaining_total) {
  const int k = static_cast<int>(ids.size());
  const bool elitist_race = elites > 0;
  Race r = start_race(ids, elites);
  RaceCounters n;
  n.max_experiments = max_experiments;
  // irace sizes its instance list to about B_left / min_survival instances beyond those seen.
  n.max_tasks = static_cast<std::int64_t>(r.new_instances + r.past_instances) +
                (remaining_total + min_survival_ - 1) / min_survival_;

  RaceOutcome outcome;
  int tasks_reached = 0;
  for (int t = 0;; ++t) {
    const int task = t + 1;  // irace's current.task
    if (task > n.max_tasks) {
      outcome.stop = "all instances (" + std::to_string(n.max_tasks) + ") evaluated";
      break;
    }
    const std::vector<int> which_alive = r.alive_columns();
    if (static_cast<int>(r.rows.size()) <= t) r.rows.emplace_back(k, kNaN);
    std::vector<int> which_exe = which_alive;
    if (elitist_race && r.any_protected()) {
      which_exe.clear();
      for (int c : which_alive) {
        if (std::isnan(r.rows[t][c])) which_exe.push_back(c);
      }
      if (which_exe.empty()) {
        // Only elites that already have this instance are alive: nothing to run or test.
        for (int& e : r.is_elite) e = std::max(0, e - 1);
        tasks_reached = task;
        outcome.alive_by_instance.push_back(static_cast<int>(which_alive.size()));
        continue;
      }
    }
    const auto n_alive = static_cast<int>(which_alive.size());
    const auto n_exe = static_cast<std::int64_t>(which_exe.size());
    outcome.stop = stop_reason(r, task, n_alive, n_exe, n);
    if (!outcome.stop.empty()) break;

    std::vector<int> exe_ids;
    for (int c : which_exe) exe_ids.push_back(ids[c]);
    const std::vector<double> costs = run_batch(iteration, r.instance_of(t), exe_ids);
    for (std::size_t e = 0; e < which_exe.size(); ++e) r.rows[t][which_exe[e]] = costs[e];
    n.used += n_exe;
    tasks_reached = task;
    // Elites that already had this instance have one fewer left to protect them.
    for (int c : which_alive) {
      if (r.is_elite[c] > 0 &&
          std::find(which_exe.begin(), which_exe.end(), c) == which_exe.end()) {
        --r.is_elite[c];
      }
    }
    const int best_column = test_and_eliminate(r, which_alive, task, elitist_race);
    const int alive_now = static_cast<int>(std::count(r.alive.begin(), r.alive.end(), true));
    outcome.alive_by_instance.push_back(alive_now);
    if (!r.any_protected() && task > options_.first_test && task % options_.each_test == 0) {
      n.no_elimination = alive_now == n_alive ? n.no_elimination + 1 : 0;
    }
    if (!report_progress(r, iteration, task, best_column, alive_now)) {
      stop_requested_ = true;
      outcome.stop = "stopped by the progress callback";
      break;
    }
  }
  outcome.instances = tasks_reached;
  outcome.evaluations = n.used;
  return rank_survivors(r, std::move(outcome));
}

// irace's extractElites: alive configurations, duplicates dropped (the lowest id kept), the best
// `count` by rank.
std::vector<int> Runner::extract_elites(const std::vector<int>& ranked_alive, int count) const {
  std::vector<int> by_id = ranked_alive;
  std::sort(by_id.begin(), by_id.end());
  std::vector<int> kept;
  for (int id : by_id) {
    const bool duplicate = std::any_of(kept.begin(), kept.end(),
                                       [&](int other) { return config(other) == config(id); });
    if (!duplicate) kept.push_back(id);
  }
  std::vector<int> elites;
  for (int id : ranked_alive) {
    if (static_cast<int>(elites.size()) == count) break;
    if (std::find(kept.begin(), kept.end(), id) != kept.end()) elites.push_back(id);
  }
  return elites;
}

// ---------------------------------------------------------------------------------------------
// Iterations (irace's R/irace.R).

IteratedRaceResult Runner::run() {
  validate(options_);
  variable_count_ = space_.variable_count();
  if (variable_count_ < 1)
    throw UsageError("iterated race: the parameter space has no tuned parameter");
  int planned = options_.iterations > 0 ? options_.iterations : two_plus_log2(variable_count_);
  min_survival_ =
      options_.min_survival > 0 ? options_.min_survival : two_plus_log2(variable_count_);
  const std::int64_t minimum = minimum_budget(options_, variable_count_);
  if (options_.max_experiments < minimum) {
    throw UsageError(
        "iterated race: max_experiments = " + std::to_string(options_.max_experiments) +
        " is below the minimum budget " + std::to_string(minimum) + " (irace 3.5, " +
        std::to_string(variable_count_) + " tuned parameters, " + std::to_string(planned) +
        " iterations, " + std::to_string(min_survival_) + " survivors)");
  }
  const int mu = std::max(options_.mu, options_.first_test);

  IteratedRaceResult result;
  result.budget = options_.max_experiments;
  std::int64_t remaining = options_.max_experiments;
  for (int iteration = 1;; ++iteration) {
    const bool first = iteration == 1;
    if (remaining <= 0) {
      result.stop_reason = "budget exhausted";
      break;
    }
    if (iteration > planned) {
      if (options_.iterations > 0) {
        result.stop_reason = "limit of iterations reached";
        break;
      }
      planned = iteration;
    }
    const std::int64_t budget = remaining / (planned - iteration + 1);
    const auto e = static_cast<std::int64_t>(elites_.size());
    std::int64_t n;
    const std::int64_t per_config_first = mu + options_.each_test * std::min(5, iteration);
    if (options_.candidate_count == CandidateCountRule::kIrace35 && !first) {
      const std::int64_t old_instances = instances_seen_;
      const std::int64_t denominator = std::max(
          per_config_first,
          round_up_to_multiple(old_instances + options_.elitist_new_instances, options_.each_test));
      n = (budget + e * old_instances) / denominator;
    } else {
      n = budget / per_config_first;
    }
    n = std::min<std::int64_t>(n, options_.max_configurations);
    if (n <= min_survival_) {
      result.stop_reason = "not enough budget to race more than the minimum survivors (" +
                           std::to_string(min_survival_) + ")";
      break;
    }
    if (!first && n <= e) {
      result.stop_reason = "not enough budget to race newly sampled configurations";
      break;
    }
    if ((n - e) * mu + e * std::min<std::int64_t>(first ? 0 : options_.elitist_new_instances, mu) >
        budget) {
      result.stop_reason = "not enough budget to race all configurations up to the first test";
      break;
    }

    IterationSummary summary;
    summary.iteration = iteration;
    summary.planned_iterations = planned;
    summary.budget = budget;
    summary.configurations = static_cast<int>(n);
    summary.elites_in = static_cast<int>(e);
    summary.new_configurations = static_cast<int>(n - e);
    std::vector<int> race_ids = elites_;
    if (first) {
      for (std::int64_t c = 0; c < n; ++c) {
        race_ids.push_back(add_candidate(space_.sample_uniform(sampling_), 0, iteration));
      }
    } else {
      const int new_count = static_cast<int>(n - e);
      update_model(iteration, planned, new_count);
      std::vector<int> parents;
      std::vector<Configuration> fresh = sample_from_model(new_count, parents);
      if (options_.soft_restart) {
        std::vector<Configuration> all;
        std::vector<int> all_parents, all_ids;
        for (int id : elites_) {
          all.push_back(config(id));
          all_parents.push_back(candidates_[id - 1].parent_id);
          all_ids.push_back(id);
        }
        for (int c = 0; c < new_count; ++c) {
          all.push_back(fresh[c]);
          all_parents.push_back(parents[c]);
          all_ids.push_back(static_cast<int>(candidates_.size()) + 1 + c);
        }
        if (soft_restart(all, all_parents, all_ids, new_count)) {
          summary.soft_restart = true;
          fresh = sample_from_model(new_count, parents);
        }
      }
      for (int c = 0; c < new_count; ++c) {
        race_ids.push_back(add_candidate(std::move(fresh[c]), parents[c], iteration));
      }
    }

    const RaceOutcome outcome =
        race(iteration, race_ids, first ? 0 : static_cast<int>(e), budget, remaining);
    remaining -= outcome.evaluations;
    const int elite_count = std::min(static_cast<int>(outcome.ranked_alive.size()), min_survival_);
    elites_ = extract_elites(outcome.ranked_alive, elite_count);
    if (first) initialise_model();

    summary.instances = outcome.instances;
    summary.evaluations = outcome.evaluations;
    summary.evaluations_total = used_;
    summary.alive = static_cast<int>(outcome.ranked_alive.size());
    summary.alive_by_instance = outcome.alive_by_instance;
    summary.elite_ids = elites_;
    summary.best_id = elites_.front();
    summary.best_mean_cost = mean_cost(summary.best_id, &summary.best_instances);
    summary.race_stop = outcome.stop;
    result.iterations.push_back(summary);
    if (stop_requested_) {
      result.stop_reason = "stopped by the progress callback";
      result.stopped_by_callback = true;
      break;
    }
    if (outcome.evaluations == 0) {
      result.stop_reason = "the race could not evaluate any configuration within its budget";
      break;
    }
  }

  result.elite_ids = elites_;
  if (!elites_.empty()) {
    result.best_id = elites_.front();
    result.best = config(result.best_id);
    result.best_mean_cost = mean_cost(result.best_id, &result.best_instances);
  }
  result.evaluations_used = used_;
  result.log = std::move(log_);
  result.candidates = std::move(candidates_);
  return result;
}

}  // namespace

void validate(const IteratedRaceOptions& o) {
  if (o.max_experiments <= 0) {
    fail_option("max_experiments", std::to_string(o.max_experiments), "must be positive");
  }
  if (o.iterations < 0)
    fail_option("iterations", std::to_string(o.iterations), "must be >= 0 (0: automatic)");
  if (o.min_survival < 0) {
    fail_option("min_survival", std::to_string(o.min_survival), "must be >= 0 (0: automatic)");
  }
  if (o.mu < 1) fail_option("mu", std::to_string(o.mu), "must be >= 1");
  if (o.first_test < 1) fail_option("first_test", std::to_string(o.first_test), "must be >= 1");
  if (o.each_test < 1) fail_option("each_test", std::to_string(o.each_test), "must be >= 1");
  if (o.first_test % o.each_test != 0) {
    fail_option("first_test", std::to_string(o.first_test),
                "must be a multiple of each_test = " + std::to_string(o.each_test));
  }
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) {
    fail_option("confidence", number(o.confidence), "out of range (0, 1)");
  }
  if (o.elitist_new_instances < 1) {
    fail_option("elitist_new_instances", std::to_string(o.elitist_new_instances), "must be >= 1");
  }
  if (o.elitist_limit < 0) {
    fail_option("elitist_limit", std::to_string(o.elitist_limit), "must be >= 0 (0: no limit)");
  }
  if (o.max_configurations < 2) {
    fail_option("max_configurations", std::to_string(o.max_configurations), "must be >= 2");
  }
  if (!(o.soft_restart_threshold >= 0.0)) {
    fail_option("soft_restart_threshold", number(o.soft_restart_threshold), "must be >= 0");
  }
}

std::int64_t minimum_budget(const IteratedRaceOptions& o, int variable_count) {
  const std::int64_t iterations = o.iterations > 0 ? o.iterations : two_plus_log2(variable_count);
  const std::int64_t survivors =
      o.min_survival > 0 ? o.min_survival : two_plus_log2(variable_count);
  const std::int64_t mu = std::max(o.mu, o.first_test);
  const std::int64_t each = o.each_test;
  const std::int64_t fresh = o.elitist_new_instances;
  const std::int64_t longest =
      iterations > 5 ? mu + each + (iterations - 5) * fresh + 5 * std::max(each, fresh)
                     : mu + each + (iterations - 1) * std::max(each, fresh);
  return (survivors + 1) * iterations * longest;
}

IteratedRaceResult iterated_race(const ParamSpace& space, const IteratedRaceOptions& options,
                                 const Evaluator& evaluate, const ProgressCallback& progress) {
  if (!evaluate) throw UsageError("iterated race: no evaluator given");
  Runner runner(space, options, evaluate, progress);
  return runner.run();
}

std::string IteratedRaceResult::brief_report() const {
  std::string text = "Iterated F-race: " + std::to_string(iterations.size()) + " iterations, " +
                     std::to_string(evaluations_used) + "/" + std::to_string(budget) +
                     " evaluations, best configuration " + std::to_string(best_id) +
                     " (mean cost " + number(best_mean_cost) + " over " +
                     std::to_string(best_instances) + " instances); stopped: " + stop_reason;
  return text;
}

std::string IteratedRaceResult::full_report() const {
  std::string text = brief_report() + "\n";
  for (const IterationSummary& s : iterations) {
    text += "iteration " + std::to_string(s.iteration) + "/" +
            std::to_string(s.planned_iterations) + ": budget " + std::to_string(s.budget) + ", " +
            std::to_string(s.configurations) + " configurations (" + std::to_string(s.elites_in) +
            " elites, " + std::to_string(s.new_configurations) + " new" +
            (s.soft_restart ? ", soft restart" : "") + "), " + std::to_string(s.instances) +
            " instances, " + std::to_string(s.evaluations) + " evaluations (" +
            std::to_string(s.evaluations_total) + " so far), " + std::to_string(s.alive) +
            " alive, best " + std::to_string(s.best_id) + " (mean " + number(s.best_mean_cost) +
            " over " + std::to_string(s.best_instances) + "); race stopped: " + s.race_stop + "\n";
  }
  return text;
}

ReplayEvaluator::ReplayEvaluator(const std::vector<EvaluationRecord>& log, Evaluator live)
    : live_(std::move(live)) {
  for (const EvaluationRecord& r : log) {
    const auto key = std::make_pair(r.config_id, r.instance_seed);
    const auto [it, inserted] = cache_.emplace(key, Logged{r.cost, false});
    if (!inserted && it->second.cost != r.cost) {
      throw UsageError("evaluation log: configuration " + std::to_string(r.config_id) +
                       " on instance seed " + std::to_string(r.instance_seed) +
                       " is logged twice with different costs (" + number(it->second.cost) + ", " +
                       number(r.cost) + ")");
    }
  }
}

std::vector<double> ReplayEvaluator::operator()(const std::vector<Evaluation>& batch) {
  std::vector<double> costs(batch.size(), 0.0);
  std::vector<Evaluation> missing;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const auto hit = cache_.find({batch[i].config_id, batch[i].instance_seed});
    if (hit != cache_.end()) {
      costs[i] = hit->second.cost;
      ++replayed_;
      if (!hit->second.served) {
        hit->second.served = true;
        ++served_;
      }
    } else {
      missing.push_back(batch[i]);
      where.push_back(i);
    }
  }
  evaluate_missing(missing, where, live_, costs, live_count_);
  return costs;
}

std::vector<std::pair<int, std::uint64_t>> ReplayEvaluator::unused_keys() const {
  std::vector<std::pair<int, std::uint64_t>> keys;
  for (const auto& [key, logged] : cache_) {
    if (!logged.served) keys.push_back(key);
  }
  return keys;
}

Evaluator ReplayEvaluator::evaluator() {
  return [this](const std::vector<Evaluation>& batch) { return (*this)(batch); };
}

double sample_truncated_normal(core::RandomStream& random, double mean, double sd, double lower,
                               double upper) {
  if (!(sd > std::numeric_limits<double>::epsilon())) return std::clamp(mean, lower, upper);
  // Robert (1995) works on the standard scale; a < b are the standardised bounds.
  double a = (lower - mean) / sd;
  double b = (upper - mean) / sd;
  // An interval entirely below the mean is sampled as its mirror image above it, so that only
  // the right-tail exponential sampler is needed.
  const bool mirrored = b <= 0.0;
  if (mirrored) {
    const double t = a;
    a = -b;
    b = -t;
  }
  double z = 0.0;
  if (a < 0.0 && b > 0.0 && b - a > std::sqrt(2.0 * std::numbers::pi)) {
    // Wide interval around the mean: plain rejection of normal draws.
    do {
      z = random.gaussian();
    } while (z < a || z > b);
  } else if (a >= 0.0 && b > a + 2.0 * std::sqrt(std::numbers::e) / (a + std::sqrt(a * a + 4.0)) *
                                     std::exp((a * 2.0 - a * std::sqrt(a * a + 4.0)) / 4.0)) {
    // Tail far from the mean: exponential proposal with Robert's optimal rate.
    const double rate = (a + std::sqrt(a * a + 4.0)) / 2.0;
    for (;;) {
      z = a - std::log(1.0 - random.uniform()) / rate;
      if (z > b) continue;
      if (random.uniform() <= std::exp(-(z - rate) * (z - rate) / 2.0)) break;
    }
  } else {
    // Narrow interval: uniform proposal.
    const double k = a > 0.0 ? a * a : 0.0;
    for (;;) {
      z = random.uniform(a, b);
      if (random.uniform() <= std::exp((k - z * z) / 2.0)) break;
    }
  }
  if (mirrored) z = -z;
  return std::clamp(mean + z * sd, lower, upper);
}

}  // namespace habanero::automode
