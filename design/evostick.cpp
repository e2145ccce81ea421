#include "design/evostick.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "core/error.h"
#include "core/format.h"
#include "core/random.h"
#include "design/replay.h"

namespace habanero::automode {

using core::UsageError;

namespace {

std::string number(double v) { return core::shortest_number(v); }

[[noreturn]] void fail_option(const std::string& field, const std::string& value,
                              const std::string& rule) {
  throw UsageError("evostick: " + field + " = " + value + " " + rule);
}

}  // namespace


void validate(const EvoStickOptions& o) {
  if (o.population < 2) {
    fail_option("population", std::to_string(o.population), "must be >= 2");
  }
  if (o.elites < 1 || o.elites >= o.population) {
    fail_option("elites", std::to_string(o.elites),
                "must be in [1, population - 1 = " + std::to_string(o.population - 1) + "]");
  }
  if (o.seeds_per_generation < 1) {
    fail_option("seeds_per_generation", std::to_string(o.seeds_per_generation), "must be >= 1");
  }
  const std::int64_t generation = static_cast<std::int64_t>(o.population) * o.seeds_per_generation;
  if (o.max_evaluations < generation) {
    fail_option("max_evaluations", std::to_string(o.max_evaluations),
                "is below one generation (population x seeds_per_generation = " +
                    std::to_string(generation) + " simulation runs)");
  }
  if (!(std::isfinite(o.mutation_amplitude) && o.mutation_amplitude >= 0.0)) {
    fail_option("mutation_amplitude", number(o.mutation_amplitude), "must be finite and >= 0");
  }
  if (!(o.mutation_probability >= 0.0 && o.mutation_probability <= 1.0)) {
    fail_option("mutation_probability", number(o.mutation_probability), "out of range [0, 1]");
  }
  if (!(o.initial_weight_amplitude >= 0.0 && o.initial_weight_amplitude <= kWeightBound)) {
    fail_option("initial_weight_amplitude", number(o.initial_weight_amplitude),
                "out of range [0, 5]");
  }
  if (o.max_generations < 0) {
    fail_option("max_generations", std::to_string(o.max_generations),
                "must be >= 0 (0: as the budget allows)");
  }
}

EvoStickResult evostick(const EvoStickOptions& options, const NetworkEvaluator& evaluate,
                        const EvoStickProgressCallback& progress) {
  validate(options);
  if (!evaluate) throw UsageError("evostick: no evaluator given");
  const int population_size = options.population;
  const int elites = options.elites;
  const int seed_count = options.seeds_per_generation;
  const std::int64_t generation_cost = static_cast<std::int64_t>(population_size) * seed_count;

  core::RandomStream initial_random(options.seed, "evostick/initial");
  core::RandomStream seed_random(options.seed, "evostick/seeds");
  core::RandomStream mutation_random(options.seed, "evostick/mutation");

  EvoStickResult result;
  result.budget = options.max_evaluations;

  std::vector<NeuralNetwork> population(population_size);
  std::vector<int> ids(population_size);
  int next_id = 1;
  for (int p = 0; p < population_size; ++p) {
    for (double& w : population[p].weights) {
      w = initial_random.uniform(-options.initial_weight_amplitude,
                                 options.initial_weight_amplitude);
    }
    ids[p] = next_id++;
    result.individuals.push_back({ids[p], 0, 0});
  }
  std::vector<int> ranking;  // population indices of the previous generation, best first

  for (int generation = 0;; ++generation) {
    if (options.max_generations > 0 && generation >= options.max_generations) {
      result.stop_reason =
          "limit of " + std::to_string(options.max_generations) + " generations reached";
      break;
    }
    const std::int64_t left = result.budget - result.evaluations_used;
    if (left < generation_cost) {
      result.stop_reason = "budget exhausted (" + std::to_string(left) +
                           " runs left, a generation needs " + std::to_string(generation_cost) +
                           ")";
      break;
    }

    if (generation > 0) {
      // Elites cloned in rank order, so that they win ties in the next ranking; mutants of
      // elites drawn uniformly.
      std::vector<NeuralNetwork> next(population_size);
      std::vector<int> next_ids(population_size);
      for (int r = 0; r < elites; ++r) {
        next[r] = population[ranking[r]];
        next_ids[r] = ids[ranking[r]];
      }
      for (int p = elites; p < population_size; ++p) {
        const int parent = ranking[mutation_random.below(static_cast<std::uint64_t>(elites))];
        next[p] = population[parent];
        for (double& w : next[p].weights) {
          if (options.mutation_probability < 1.0 &&
              !mutation_random.bernoulli(options.mutation_probability)) {
            continue;
          }
          w = std::clamp(
              w + mutation_random.uniform(-options.mutation_amplitude, options.mutation_amplitude),
              -kWeightBound, kWeightBound);
        }
        next_ids[p] = next_id++;
        result.individuals.push_back({next_ids[p], ids[parent], generation});
      }
      population = std::move(next);
      ids = std::move(next_ids);
    }

    // Distinct seeds, so that (id, seed) names one simulation within the generation.
    GenerationSummary summary;
    summary.generation = generation;
    std::set<std::uint64_t> drawn;
    while (static_cast<int>(summary.seeds.size()) < seed_count) {
      const std::uint64_t s = seed_random.next_u64();
      if (drawn.insert(s).second) summary.seeds.push_back(s);
    }

    std::vector<NetworkEvaluation> batch;
    batch.reserve(static_cast<std::size_t>(generation_cost));
    for (int p = 0; p < population_size; ++p) {
      for (const std::uint64_t s : summary.seeds) {
        batch.push_back({ids[p], generation, s, &population[p]});
      }
    }
    const std::vector<double> costs = evaluate(batch);
    if (costs.size() != batch.size()) {
      throw UsageError("evostick: the evaluator returned " + std::to_string(costs.size()) +
                       " costs for " + std::to_string(batch.size()) + " evaluations");
    }
    for (std::size_t e = 0; e < batch.size(); ++e) {
      if (!std::isfinite(costs[e])) {
        throw UsageError("evostick: non-finite cost " + number(costs[e]) + " for individual " +
                         std::to_string(batch[e].individual_id) + " on seed " +
                         std::to_string(batch[e].seed) + " (generation " +
                         std::to_string(generation) + ")");
      }
      result.log.push_back({generation, batch[e].individual_id, batch[e].seed, costs[e]});
    }
    result.evaluations_used += generation_cost;

    std::vector<double> means(population_size, 0.0);
    double total = 0.0;
    for (int p = 0; p < population_size; ++p) {
      double sum = 0.0;
      for (int s = 0; s < seed_count; ++s)
        sum += costs[static_cast<std::size_t>(p * seed_count + s)];
      total += sum;
      means[p] = sum / seed_count;
    }
    ranking.resize(population_size);
    for (int p = 0; p < population_size; ++p) ranking[p] = p;
    std::stable_sort(ranking.begin(), ranking.end(),
                     [&](int a, int b) { return means[a] < means[b]; });

    summary.best_id = ids[ranking.front()];
    summary.best_mean_cost = means[ranking.front()];
    summary.worst_mean_cost = means[ranking.back()];
    summary.mean_cost = total / static_cast<double>(generation_cost);
    summary.evaluations = generation_cost;
    summary.evaluations_total = result.evaluations_used;
    summary.budget = result.budget;
    for (const int p : ranking) summary.ranking.push_back(ids[p]);

    result.generations = generation + 1;
    result.best = population[ranking.front()];
    result.best_id = summary.best_id;
    result.best_mean_cost = summary.best_mean_cost;
    result.final_population.clear();
    result.final_ids.clear();
    for (const int p : ranking) {
      result.final_population.push_back(population[p]);
      result.final_ids.push_back(ids[p]);
    }
    result.summaries.push_back(std::move(summary));
    if (progress && !progress(result.summaries.back())) {
      result.stopped_by_callback = true;
      result.stop_reason = "stopped by the progress callback";
      break;
    }
  }
  return result;
}

std::string EvoStickResult::brief_report() const {
  return "EvoStick: " + std::to_string(generations) + " generations, " +
         std::to_string(evaluations_used) + "/" + std::to_string(budget) +
         " evaluations, best individual " + std::to_string(best_id) + " (mean cost " +
         number(best_mean_cost) + " on the last generation's seeds); stopped: " + stop_reason;
}

std::string EvoStickResult::full_report() const {
  std::string text = brief_report() + "\n";
  for (const GenerationSummary& s : summaries) {
    text += "generation " + std::to_string(s.generation) + ": best " + std::to_string(s.best_id) +
            " (mean " + number(s.best_mean_cost) + "), population mean " + number(s.mean_cost) +
            ", worst mean " + number(s.worst_mean_cost) + ", " + std::to_string(s.evaluations) +
            " evaluations (" + std::to_string(s.evaluations_total) + "/" +
            std::to_string(s.budget) + ")\n";
  }
  return text;
}

// ---------------------------------------------------------------------------------------------
// Resumption

NetworkReplayEvaluator::NetworkReplayEvaluator(const std::vector<NetworkEvaluationRecord>& log,
                                               NetworkEvaluator live)
    : live_(std::move(live)) {
  for (const NetworkEvaluationRecord& r : log) {
    const auto [it, inserted] =
        cache_.emplace(std::make_pair(r.individual_id, r.seed), Logged{r.cost, false});
    if (!inserted && it->second.cost != r.cost) {
      throw UsageError("evaluation log: individual " + std::to_string(r.individual_id) +
                       " on seed " + std::to_string(r.seed) +
                       " is logged twice with different costs (" + number(it->second.cost) + ", " +
                       number(r.cost) + ")");
    }
  }
}

std::vector<double> NetworkReplayEvaluator::operator()(
    const std::vector<NetworkEvaluation>& batch) {
  std::vector<double> costs(batch.size(), 0.0);
  std::vector<NetworkEvaluation> missing;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const auto hit = cache_.find({batch[i].individual_id, batch[i].seed});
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

std::vector<std::pair<int, std::uint64_t>> NetworkReplayEvaluator::unused_keys() const {
  std::vector<std::pair<int, std::uint64_t>> keys;
  for (const auto& [key, logged] : cache_) {
    if (!logged.served) keys.push_back(key);
  }
  return keys;
}

NetworkEvaluator NetworkReplayEvaluator::evaluator() {
  return [this](const std::vector<NetworkEvaluation>& batch) { return (*this)(batch); };
}

}  // namespace habanero::automode
