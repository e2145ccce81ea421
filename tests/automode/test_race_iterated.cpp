#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "automode/fsm_string.h"
#include "design/iterated_race.h"
#include "design/param_space.h"
#include "core/error.h"
#include "core/random.h"

namespace habanero::automode {
namespace {

using ::testing::HasSubstr;

// A small space with every kind of parameter and a condition: x real [0, 10], k integer [1, 20],
// c categorical {0..3}, y real [0, 1] active only when c == 2. N_param = 4, so irace runs
// floor(2 + log2 4) = 4 iterations, races stop at 4 survivors and the minimum budget is
// (4 + 1) · 4 · (5 + 1 + 3) = 180.
ParamSpace SyntheticSpace() {
  std::vector<ParamDef> p(4);
  p[0].name = "x";
  p[0].command_switch = "--x ";
  p[0].type = ParamType::kReal;
  p[0].lower = ParamBound::fixed(0.0);
  p[0].upper = ParamBound::fixed(10.0);
  p[1].name = "k";
  p[1].command_switch = "--k ";
  p[1].type = ParamType::kInteger;
  p[1].lower = ParamBound::fixed(1.0);
  p[1].upper = ParamBound::fixed(20.0);
  p[2].name = "c";
  p[2].command_switch = "--c ";
  p[2].values = {0, 1, 2, 3};
  p[3].name = "y";
  p[3].command_switch = "--y ";
  p[3].type = ParamType::kReal;
  p[3].lower = ParamBound::fixed(0.0);
  p[3].upper = ParamBound::fixed(1.0);
  p[3].condition = ParamCondition::in(2, {2});
  return ParamSpace(std::move(p));
}

// Noise-free cost of the synthetic problem; the optimum x = 7.3, k = 13, c = 2, y = 0.25 costs 0.
double TrueCost(const Configuration& c) {
  double f = std::abs(*c.values[0] - 7.3) / 10.0 + std::abs(*c.values[1] - 13.0) / 19.0;
  f += *c.values[2] == 2.0 ? std::abs(*c.values[3] - 0.25) : 1.0;
  return f;
}

// What a simulation returns: the true cost, an instance effect shared by every configuration
// (sd 0.2; the blocking the Friedman test removes) and noise of this run (sd 0.1), both drawn
// from the instance seed (and the configuration), so the cost of an evaluation is fixed.
double NoisyCost(const Evaluation& e) {
  core::RandomStream instance(e.instance_seed, "test/instance");
  core::RandomStream run(e.instance_seed ^ (0x9e3779b97f4a7c15ULL * e.config_id), "test/run");
  return TrueCost(*e.configuration) + 0.2 * instance.gaussian() + 0.1 * run.gaussian();
}

std::vector<double> Sequential(const std::vector<Evaluation>& batch) {
  std::vector<double> costs;
  for (const Evaluation& e : batch) costs.push_back(NoisyCost(e));
  return costs;
}

IteratedRaceOptions Options(std::int64_t budget, std::uint64_t seed) {
  IteratedRaceOptions o;
  o.max_experiments = budget;
  o.seed = seed;
  return o;
}

void ExpectSameRun(const IteratedRaceResult& a, const IteratedRaceResult& b) {
  EXPECT_EQ(a.log, b.log);
  EXPECT_EQ(a.candidates, b.candidates);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.elite_ids, b.elite_ids);
  EXPECT_EQ(a.best_id, b.best_id);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best_mean_cost, b.best_mean_cost);
  EXPECT_EQ(a.evaluations_used, b.evaluations_used);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
}

TEST(IteratedRace, OptionsAreValidatedWithTheFieldName) {
  IteratedRaceOptions o = Options(1000, 1);
  o.confidence = 1.5;
  EXPECT_THAT([&] { validate(o); },
              ::testing::ThrowsMessage<core::UsageError>(HasSubstr("confidence = 1.5")));
  o = Options(0, 1);
  EXPECT_THAT([&] { validate(o); },
              ::testing::ThrowsMessage<core::UsageError>(HasSubstr("max_experiments = 0")));
  o = Options(1000, 1);
  o.first_test = 3;
  o.each_test = 2;
  EXPECT_THAT([&] { validate(o); },
              ::testing::ThrowsMessage<core::UsageError>(HasSubstr("first_test = 3")));
  EXPECT_NO_THROW(validate(Options(1000, 1)));
}

TEST(IteratedRace, MinimumBudgetIsIracesAndIsEnforced) {
  // Habanero: N_iter = floor(2 + log2 105) = 8 = survivors; (8 + 1) · 8 · (5 + 1 + 3 + 5) = 1008.
  EXPECT_EQ(minimum_budget(Options(1, 1), 105), 1008);
  EXPECT_EQ(minimum_budget(Options(1, 1), 4), 180);
  const ParamSpace space = SyntheticSpace();
  EXPECT_THAT([&] { iterated_race(space, Options(179, 1), Sequential); },
              ::testing::ThrowsMessage<core::UsageError>(HasSubstr("minimum budget 180")));
  EXPECT_NO_THROW(iterated_race(space, Options(180, 1), Sequential));
}

// Recomputes, from the log and the summaries alone, the iteration budgets and candidate counts
// of irace 3.5 (docs/original.md §7 and computeNbConfigurations).
TEST(IteratedRace, IterationBudgetsAndCandidateCountsFollowIrace) {
  const ParamSpace space = SyntheticSpace();
  for (const std::int64_t budget : {180, 600, 1500, 5000}) {
    const IteratedRaceResult r = iterated_race(space, Options(budget, 3), Sequential);
    ASSERT_FALSE(r.iterations.empty());
    std::int64_t used_before = 0;
    int seen_before = 0;
    int elites_before = 0;
    for (const IterationSummary& s : r.iterations) {
      const int i = s.iteration;
      EXPECT_EQ(s.planned_iterations, std::max(4, i));
      EXPECT_EQ(s.budget, (budget - used_before) / (s.planned_iterations - i + 1)) << i;
      const std::int64_t per_config = std::max<std::int64_t>(5 + std::min(5, i), seen_before + 1);
      const std::int64_t expected =
          i == 1 ? s.budget / 6 : (s.budget + elites_before * seen_before) / per_config;
      EXPECT_EQ(s.configurations, std::min<std::int64_t>(expected, 1024)) << "iteration " << i;
      EXPECT_EQ(s.elites_in, elites_before);
      EXPECT_EQ(s.new_configurations, s.configurations - s.elites_in);
      EXPECT_LE(s.evaluations, s.budget);
      used_before += s.evaluations;
      EXPECT_EQ(s.evaluations_total, used_before);
      for (const EvaluationRecord& e : r.log) {
        if (e.iteration == i) seen_before = std::max(seen_before, e.instance + 1);
      }
      elites_before = static_cast<int>(s.elite_ids.size());
      EXPECT_LE(elites_before, 4);
    }
  }
  // The simplified rule of docs/original.md §7: N_i = floor(B_i / (5 + min(5, i))).
  IteratedRaceOptions o = Options(3000, 3);
  o.candidate_count = CandidateCountRule::kReferenceSummary;
  const IteratedRaceResult r = iterated_race(space, o, Sequential);
  for (const IterationSummary& s : r.iterations) {
    EXPECT_EQ(s.configurations, s.budget / (5 + std::min(5, s.iteration))) << s.iteration;
  }
}

TEST(IteratedRace, BudgetIsNeverExceeded) {
  const ParamSpace space = SyntheticSpace();
  for (const std::int64_t budget : {180, 181, 199, 250, 333, 517, 1000, 2500}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      std::int64_t asked = 0;
      const Evaluator counting = [&](const std::vector<Evaluation>& batch) {
        asked += static_cast<std::int64_t>(batch.size());
        return Sequential(batch);
      };
      const IteratedRaceResult r = iterated_race(space, Options(budget, seed), counting);
      EXPECT_LE(asked, budget) << "budget " << budget << " seed " << seed;
      EXPECT_EQ(asked, r.evaluations_used);
      EXPECT_EQ(static_cast<std::int64_t>(r.log.size()), asked);
      std::int64_t sum = 0;
      for (const IterationSummary& s : r.iterations) sum += s.evaluations;
      EXPECT_EQ(sum, asked);
      // The run ends for lack of budget (exhausted, or too little for another race).
      EXPECT_THAT(r.stop_reason, HasSubstr("budget"));
    }
  }
  // The Habanero space at its minimum budget and a little above.
  const ParamSpace habanero = habanero_param_space();
  for (const std::int64_t budget : {1008, 1500}) {
    const IteratedRaceResult r =
        iterated_race(habanero, Options(budget, 5), [](const std::vector<Evaluation>& batch) {
          return std::vector<double>(batch.size(), 1.0);  // all ties: nothing is ever dropped
        });
    EXPECT_LE(r.evaluations_used, budget);
    EXPECT_EQ(static_cast<std::int64_t>(r.log.size()), r.evaluations_used);
  }
}

TEST(IteratedRace, FindsTheOptimumOfANoisyProblem) {
  const ParamSpace space = SyntheticSpace();
  double sum = 0.0;
  const int runs = 5;
  for (int seed = 1; seed <= runs; ++seed) {
    const IteratedRaceResult r = iterated_race(space, Options(1500, seed), Sequential);
    const Configuration& best = r.best;
    EXPECT_EQ(*best.values[2], 2.0) << space.describe(best);
    EXPECT_NEAR(*best.values[1], 13.0, 2.0) << space.describe(best);
    EXPECT_NEAR(*best.values[0], 7.3, 1.5) << space.describe(best);
    EXPECT_LT(TrueCost(best), 0.25) << space.describe(best);
    sum += TrueCost(best);
  }
  // A uniform sample of 1500 configurations would typically have a best true cost of ~0.1 yet
  // could not tell it apart under this noise; the race's picks average well below that.
  EXPECT_LT(sum / runs, 0.1);
}

TEST(IteratedRace, SameSeedSameRunOtherSeedOtherRun) {
  const ParamSpace space = SyntheticSpace();
  const IteratedRaceResult a = iterated_race(space, Options(800, 42), Sequential);
  const IteratedRaceResult b = iterated_race(space, Options(800, 42), Sequential);
  ExpectSameRun(a, b);
  const IteratedRaceResult c = iterated_race(space, Options(800, 43), Sequential);
  EXPECT_NE(a.log, c.log);
}

TEST(IteratedRace, BatchEvaluationOrderDoesNotChangeTheRun) {
  const ParamSpace space = SyntheticSpace();
  const IteratedRaceResult sequential = iterated_race(space, Options(900, 7), Sequential);
  const Evaluator reversed = [](const std::vector<Evaluation>& batch) {
    std::vector<double> costs(batch.size());
    for (std::size_t i = batch.size(); i-- > 0;) costs[i] = NoisyCost(batch[i]);
    return costs;
  };
  ExpectSameRun(sequential, iterated_race(space, Options(900, 7), reversed));
  const Evaluator threaded = [](const std::vector<Evaluation>& batch) {
    std::vector<double> costs(batch.size());
    std::vector<std::thread> workers;
    for (std::size_t w = 0; w < 3; ++w) {
      workers.emplace_back([&, w] {
        for (std::size_t i = w; i < batch.size(); i += 3) costs[i] = NoisyCost(batch[i]);
      });
    }
    for (std::thread& t : workers) t.join();
    return costs;
  };
  ExpectSameRun(sequential, iterated_race(space, Options(900, 7), threaded));
}

TEST(IteratedRace, FirstTestAfterFiveInstancesThenEveryInstance) {
  const ParamSpace space = SyntheticSpace();
  const IteratedRaceResult r = iterated_race(space, Options(1500, 2), Sequential);
  const int n1 = r.iterations.front().configurations;
  std::map<int, int> per_instance;  // iteration 1: evaluations per instance
  for (const EvaluationRecord& e : r.log) {
    if (e.iteration == 1) ++per_instance[e.instance];
  }
  // Nobody is dropped before the first test, after the fifth instance.
  for (int instance = 0; instance < 5; ++instance) EXPECT_EQ(per_instance[instance], n1);
  // This problem is easy enough that the first test drops someone.
  ASSERT_GT(per_instance.size(), 5u);
  EXPECT_LT(per_instance[5], n1);
}

TEST(IteratedRace, ElitesKeepTheirResultsAndSeeNewInstancesFirst) {
  const ParamSpace space = SyntheticSpace();
  const IteratedRaceResult r = iterated_race(space, Options(2000, 4), Sequential);
  std::set<std::pair<int, int>> pairs;
  for (const EvaluationRecord& e : r.log) {
    EXPECT_TRUE(pairs.insert({e.config_id, e.instance}).second)
        << "configuration " << e.config_id << " run twice on instance " << e.instance;
  }
  ASSERT_GE(r.iterations.size(), 2u);
  int seen = 0;
  std::vector<int> previous_elites;
  for (const IterationSummary& s : r.iterations) {
    std::vector<const EvaluationRecord*> mine;
    for (const EvaluationRecord& e : r.log) {
      if (e.iteration == s.iteration) mine.push_back(&e);
    }
    ASSERT_FALSE(mine.empty());
    // The first instance of every race is a new one, and every configuration runs on it,
    // elites included.
    EXPECT_EQ(mine.front()->instance, seen);
    int on_first = 0;
    for (const EvaluationRecord* e : mine) on_first += e->instance == seen ? 1 : 0;
    EXPECT_EQ(on_first, s.configurations);
    for (int elite : previous_elites) {
      EXPECT_TRUE(std::any_of(mine.begin(), mine.end(), [&](const EvaluationRecord* e) {
        return e->config_id == elite && e->instance == seen;
      }));
    }
    for (const EvaluationRecord* e : mine) seen = std::max(seen, e->instance + 1);
    previous_elites = s.elite_ids;
  }
}

// An elite cannot be eliminated while the race has not yet passed every instance it had
// results on: after instance t of the race (the first is new, then past ones), an elite holding
// h > t − 1 past instances is still protected, hence alive.
TEST(IteratedRace, ElitesAreProtectedUntilTheyPassTheirInstances) {
  const ParamSpace space = SyntheticSpace();
  // Almost no run-to-run noise: the tests are decisive and eliminate whoever they can.
  const Evaluator sharp = [](const std::vector<Evaluation>& batch) {
    std::vector<double> costs;
    for (const Evaluation& e : batch) {
      core::RandomStream instance(e.instance_seed, "test/instance");
      core::RandomStream run(e.instance_seed ^ static_cast<std::uint64_t>(e.config_id), "r");
      costs.push_back(TrueCost(*e.configuration) + 0.2 * instance.gaussian() +
                      0.001 * run.gaussian());
    }
    return costs;
  };
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const IteratedRaceResult r = iterated_race(space, Options(2000, seed), sharp);
    int seen = 0;
    std::vector<int> elites;
    for (const IterationSummary& s : r.iterations) {
      std::vector<int> held;
      for (int elite : elites) {
        int h = 0;
        for (const EvaluationRecord& e : r.log) {
          h += e.config_id == elite && e.instance < seen && e.iteration < s.iteration ? 1 : 0;
        }
        held.push_back(h);
      }
      for (std::size_t t = 1; t <= s.alive_by_instance.size(); ++t) {
        const auto protected_elites = std::count_if(
            held.begin(), held.end(), [&](int h) { return h > static_cast<int>(t) - 1; });
        EXPECT_GE(s.alive_by_instance[t - 1], protected_elites)
            << "seed " << seed << " iteration " << s.iteration << " instance " << t;
        checked += protected_elites > 0 ? 1 : 0;
      }
      for (const EvaluationRecord& e : r.log) {
        if (e.iteration == s.iteration) seen = std::max(seen, e.instance + 1);
      }
      elites = s.elite_ids;
    }
  }
  EXPECT_GT(checked, 20);
}

// irace's elitistLimit: once no elite is protected any more, two consecutive tests that
// eliminate nothing end the race; with the limit off, no race ends that way.
TEST(IteratedRace, ElitistLimitEndsRacesThatStopEliminating) {
  const ParamSpace space = SyntheticSpace();
  int limited = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    for (const IterationSummary& s :
         iterated_race(space, Options(1500, seed), Sequential).iterations) {
      if (s.race_stop.find("elitist limit") != std::string::npos) {
        ++limited;
        // Two tests, each after an instance, with the same number alive before and after.
        const std::vector<int>& alive = s.alive_by_instance;
        ASSERT_GE(alive.size(), 7u);
        EXPECT_EQ(alive[alive.size() - 1], alive[alive.size() - 2]);
        EXPECT_EQ(alive[alive.size() - 2], alive[alive.size() - 3]);
      }
    }
    IteratedRaceOptions off = Options(1500, seed);
    off.elitist_limit = 0;
    for (const IterationSummary& s : iterated_race(space, off, Sequential).iterations) {
      EXPECT_EQ(s.race_stop.find("elitist limit"), std::string::npos);
    }
  }
  EXPECT_GT(limited, 3);
}

// The instances seen before are revisited in random order (irace's sampleInstances), or in
// their original order when that is off.
TEST(IteratedRace, PastInstancesAreRevisitedInRandomOrder) {
  const ParamSpace space = SyntheticSpace();
  const auto past_orders = [&](const IteratedRaceOptions& o) {
    const IteratedRaceResult r = iterated_race(space, o, Sequential);
    std::vector<std::vector<int>> orders;
    int seen = 0;
    for (const IterationSummary& s : r.iterations) {
      std::vector<int> order;
      for (const EvaluationRecord& e : r.log) {
        if (e.iteration == s.iteration && e.instance < seen &&
            std::find(order.begin(), order.end(), e.instance) == order.end()) {
          order.push_back(e.instance);
        }
      }
      if (order.size() > 2) orders.push_back(order);
      for (const EvaluationRecord& e : r.log) {
        if (e.iteration == s.iteration) seen = std::max(seen, e.instance + 1);
      }
    }
    return orders;
  };
  const std::vector<std::vector<int>> shuffled = past_orders(Options(2000, 21));
  ASSERT_FALSE(shuffled.empty());
  EXPECT_TRUE(std::any_of(shuffled.begin(), shuffled.end(), [](const std::vector<int>& o) {
    return !std::is_sorted(o.begin(), o.end());
  }));
  IteratedRaceOptions in_order = Options(2000, 21);
  in_order.sample_instances = false;
  const std::vector<std::vector<int>> sorted = past_orders(in_order);
  ASSERT_FALSE(sorted.empty());
  for (const std::vector<int>& o : sorted) EXPECT_TRUE(std::is_sorted(o.begin(), o.end()));
}

TEST(IteratedRace, ModelSamplesComeFromThePreviousElitesAndAreValid) {
  const ParamSpace space = habanero_param_space();
  std::set<int> evaluated;
  const Evaluator structural = [&](const std::vector<Evaluation>& batch) {
    std::vector<double> costs;
    for (const Evaluation& e : batch) {
      // Every configuration the race produces is a machine the FSM parser accepts.
      const FsmSpec spec = parse_fsm(to_fsm_string(space, *e.configuration));
      evaluated.insert(e.config_id);
      core::RandomStream noise(e.instance_seed ^ static_cast<std::uint64_t>(e.config_id), "n");
      double cost = 0.3 * noise.gaussian();
      cost += spec.states.size() == 2 ? 0.0 : 1.0;
      cost += spec.states[0].behaviour.id == BehaviourId::kExploration ? 0.0 : 1.0;
      if (spec.states.size() > 1) {
        cost += spec.states[1].behaviour.id == BehaviourId::kStop ? 0.0 : 1.0;
      } else {
        cost += 1.0;
      }
      costs.push_back(cost);
    }
    return costs;
  };
  const IteratedRaceResult r = iterated_race(space, Options(4000, 9), structural);
  EXPECT_LE(r.evaluations_used, 4000);
  std::map<int, std::vector<int>> elites_of;
  for (const IterationSummary& s : r.iterations) elites_of[s.iteration] = s.elite_ids;
  for (const CandidateRecord& c : r.candidates) {
    ASSERT_NO_THROW(space.validate(c.configuration)) << space.describe(c.configuration);
    if (c.iteration == 1) {
      EXPECT_EQ(c.parent_id, 0);
    } else {
      const std::vector<int>& parents = elites_of[c.iteration - 1];
      EXPECT_NE(std::find(parents.begin(), parents.end(), c.parent_id), parents.end());
    }
  }
  EXPECT_EQ(evaluated.size(), r.candidates.size());
  // The structure the cost rewards is found: 2 states, Exploration then Stop.
  const FsmSpec best = to_fsm_spec(space, r.best);
  ASSERT_EQ(best.states.size(), 2u) << to_fsm_string(space, r.best);
  EXPECT_EQ(best.states[0].behaviour.id, BehaviourId::kExploration);
  EXPECT_EQ(best.states[1].behaviour.id, BehaviourId::kStop);
}

// The sampling model, measured on what it produced. In iteration 2 every parent is an elite of
// iteration 1 with a uniform model, so with N_iter = 4:
// - P(child's c = parent's c) = 1/4 · (1 − 1/4) + 1/4 = 0.4375 (below the cap 0.2^(1/4) = 0.67);
// - the rank-1 elite of E is the parent with probability E / (E (E + 1) / 2) = 2 / (E + 1).
// And the standard deviations shrink: children stray less from their parents later on.
TEST(IteratedRace, SamplingModelFollowsIrace) {
  const ParamSpace space = SyntheticSpace();
  double same = 0.0, children = 0.0, from_best = 0.0, expected_from_best = 0.0;
  std::vector<double> stray_early, stray_late;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    IteratedRaceOptions o = Options(1500, seed);
    o.soft_restart = false;  // a restart would flatten the models being measured
    const IteratedRaceResult r = iterated_race(space, o, Sequential);
    ASSERT_GE(r.iterations.size(), 4u);
    const std::vector<int>& elites1 = r.iterations[0].elite_ids;
    const double e = static_cast<double>(elites1.size());
    for (const CandidateRecord& c : r.candidates) {
      const Configuration& parent =
          c.parent_id > 0 ? r.candidates[c.parent_id - 1].configuration : c.configuration;
      const double stray = std::abs(*c.configuration.values[0] - *parent.values[0]);
      if (c.iteration == 2) {
        children += 1.0;
        same += *c.configuration.values[2] == *parent.values[2] ? 1.0 : 0.0;
        from_best += c.parent_id == elites1.front() ? 1.0 : 0.0;
        expected_from_best += 2.0 / (e + 1.0);
        stray_early.push_back(stray);
      } else if (c.iteration == 4) {
        stray_late.push_back(stray);
      }
    }
  }
  ASSERT_GT(children, 500.0);
  // Binomial standard errors are about 0.015 and 0.02 here: tolerances of 3+ of them.
  EXPECT_NEAR(same / children, 0.4375, 0.05);
  EXPECT_NEAR(from_best / children, expected_from_best / children, 0.06);
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  EXPECT_LT(median(stray_late), 0.8 * median(stray_early));
}

TEST(IteratedRace, ResumeByReplayAfterAnInterruption) {
  const ParamSpace space = SyntheticSpace();
  const IteratedRaceOptions options = Options(1200, 11);
  const IteratedRaceResult uninterrupted = iterated_race(space, options, Sequential);
  for (const std::int64_t stop_after : {1, 137, 500, 1111}) {
    // The caller's own checkpoint: completed evaluations, recorded as they finish (here in
    // reverse batch order), until the run is killed in the middle of a batch.
    std::vector<EvaluationRecord> completed;
    const Evaluator dying = [&](const std::vector<Evaluation>& batch) {
      std::vector<double> costs(batch.size());
      for (std::size_t i = batch.size(); i-- > 0;) {
        if (static_cast<std::int64_t>(completed.size()) == stop_after) throw core::Interrupted();
        costs[i] = NoisyCost(batch[i]);
        completed.push_back(
            {0, batch[i].config_id, batch[i].instance, batch[i].instance_seed, costs[i]});
      }
      return costs;
    };
    EXPECT_THROW(iterated_race(space, options, dying), core::Interrupted);
    ASSERT_EQ(static_cast<std::int64_t>(completed.size()), stop_after);

    std::int64_t live = 0;
    ReplayEvaluator replay(completed, [&](const std::vector<Evaluation>& batch) {
      live += static_cast<std::int64_t>(batch.size());
      return Sequential(batch);
    });
    const IteratedRaceResult resumed = iterated_race(space, options, replay.evaluator());
    ExpectSameRun(uninterrupted, resumed);
    EXPECT_EQ(replay.replayed(), stop_after);
    EXPECT_EQ(replay.unused(), 0);
    EXPECT_EQ(live, uninterrupted.evaluations_used - stop_after);
    EXPECT_EQ(replay.evaluated_live(), live);
  }
}

TEST(IteratedRace, ResumeAfterTheProgressCallbackStopsTheRun) {
  const ParamSpace space = SyntheticSpace();
  const IteratedRaceOptions options = Options(1200, 12);
  const IteratedRaceResult uninterrupted = iterated_race(space, options, Sequential);
  const IteratedRaceResult stopped = iterated_race(
      space, options, Sequential, [](const Progress& p) { return p.evaluations_used < 450; });
  EXPECT_TRUE(stopped.stopped_by_callback);
  EXPECT_THAT(stopped.stop_reason, HasSubstr("progress callback"));
  EXPECT_GE(stopped.evaluations_used, 450);
  EXPECT_LT(stopped.evaluations_used, uninterrupted.evaluations_used);
  // The stopped run is the uninterrupted one up to where it stopped.
  ASSERT_LE(stopped.log.size(), uninterrupted.log.size());
  EXPECT_TRUE(std::equal(stopped.log.begin(), stopped.log.end(), uninterrupted.log.begin()));
  EXPECT_NE(stopped.best_id, 0);

  ReplayEvaluator replay(stopped.log, Sequential);
  ExpectSameRun(uninterrupted, iterated_race(space, options, replay.evaluator()));
  EXPECT_EQ(replay.replayed(), static_cast<std::int64_t>(stopped.log.size()));
  EXPECT_EQ(replay.unused(), 0);
}

TEST(IteratedRace, ProgressReportsEveryInstance) {
  const ParamSpace space = SyntheticSpace();
  std::vector<Progress> reports;
  const IteratedRaceResult r =
      iterated_race(space, Options(700, 13), Sequential, [&](const Progress& p) {
        reports.push_back(p);
        EXPECT_NE(p.best, nullptr);
        return true;
      });
  ASSERT_FALSE(reports.empty());
  std::int64_t last = 0;
  for (const Progress& p : reports) {
    EXPECT_GE(p.evaluations_used, last);
    last = p.evaluations_used;
    EXPECT_EQ(p.budget, 700);
    EXPECT_GE(p.alive, 1);
    ASSERT_GE(p.best_id, 1);
    ASSERT_LE(p.best_id, static_cast<int>(r.candidates.size()));
    EXPECT_TRUE(std::isfinite(p.best_mean_cost));
  }
  EXPECT_EQ(reports.back().evaluations_used, r.evaluations_used);
  EXPECT_EQ(reports.back().iteration, r.iterations.back().iteration);
  EXPECT_THAT(r.brief_report(), HasSubstr("best configuration " + std::to_string(r.best_id)));
  EXPECT_THAT(r.full_report(), HasSubstr("iteration 1/4"));
}

TEST(IteratedRace, SoftRestartWhenConfigurationsCoincide) {
  // One categorical parameter with three values: from iteration 2 on, more than three
  // configurations race, so two must be identical (pigeonhole), which triggers the restart.
  std::vector<ParamDef> p(1);
  p[0].name = "m";
  p[0].command_switch = "--m ";
  p[0].values = {0, 1, 2};
  const ParamSpace tiny(std::move(p));
  const Evaluator cost = [](const std::vector<Evaluation>& batch) {
    std::vector<double> costs;
    for (const Evaluation& e : batch) {
      core::RandomStream noise(e.instance_seed + static_cast<std::uint64_t>(e.config_id), "n");
      costs.push_back(*e.configuration->values[0] + noise.gaussian());
    }
    return costs;
  };
  const IteratedRaceResult r = iterated_race(tiny, Options(600, 1), cost);
  ASSERT_GE(r.iterations.size(), 2u);
  EXPECT_FALSE(r.iterations[0].soft_restart);
  EXPECT_TRUE(r.iterations[1].soft_restart);
  // Elites are distinct configurations.
  for (const IterationSummary& s : r.iterations) {
    std::set<double> values;
    for (int id : s.elite_ids) values.insert(*r.candidates[id - 1].configuration.values[0]);
    EXPECT_EQ(values.size(), s.elite_ids.size());
  }
  IteratedRaceOptions off = Options(600, 1);
  off.soft_restart = false;
  for (const IterationSummary& s : iterated_race(tiny, off, cost).iterations) {
    EXPECT_FALSE(s.soft_restart);
  }
}

TEST(IteratedRace, EvaluatorErrorsAreReported) {
  const ParamSpace space = SyntheticSpace();
  EXPECT_THAT(
      [&] {
        iterated_race(space, Options(500, 1), [](const std::vector<Evaluation>& batch) {
          std::vector<double> costs(batch.size(), 1.0);
          costs.back() = NAN;
          return costs;
        });
      },
      ::testing::ThrowsMessage<core::UsageError>(HasSubstr("costs must be finite")));
  EXPECT_THAT(
      [&] {
        iterated_race(space, Options(500, 1), [](const std::vector<Evaluation>& batch) {
          return std::vector<double>(batch.size() - 1, 1.0);
        });
      },
      ::testing::ThrowsMessage<core::UsageError>(HasSubstr("returned 19 costs for a batch of 20")));
  const std::vector<EvaluationRecord> conflicting = {{1, 3, 0, 99, 1.0}, {1, 3, 0, 99, 2.0}};
  EXPECT_THROW(ReplayEvaluator(conflicting, Sequential), core::UsageError);
}

// Mean of N(mean, sd²) truncated to [a, b] (Johnson, Kotz & Balakrishnan 1994, §10.1).
double TruncatedMean(double mean, double sd, double a, double b) {
  const auto phi = [](double z) {
    return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
  };
  const auto cdf = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const double alpha = (a - mean) / sd, beta = (b - mean) / sd;
  return mean + sd * (phi(alpha) - phi(beta)) / (cdf(beta) - cdf(alpha));
}

TEST(TruncatedNormal, MeanMatchesTheoryInEveryRegime) {
  struct Case {
    double mean, sd, lower, upper;
  };
  // Wide around the mean (normal rejection), narrow (uniform proposal), right tail and left
  // tail (exponential proposal, the latter mirrored), mean far outside the interval.
  const std::vector<Case> cases = {{0, 1, -2, 3},     {0, 1, -0.2, 0.3}, {0, 1, 3, 6},
                                   {0, 1, -6, -3},    {10, 1, 0, 1},     {5, 2, 0, 10},
                                   {0.5, 0.05, 0, 1}, {2, 1, 2, 2.5}};
  core::RandomStream random(5, "test/tnorm");
  const int n = 20000;
  for (const Case& c : cases) {
    double sum = 0.0, sum_sq = 0.0;
    for (int i = 0; i < n; ++i) {
      const double x = sample_truncated_normal(random, c.mean, c.sd, c.lower, c.upper);
      ASSERT_GE(x, c.lower);
      ASSERT_LE(x, c.upper);
      sum += x;
      sum_sq += x * x;
    }
    const double mean = sum / n;
    const double sd = std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
    // Five standard errors of the sample mean.
    EXPECT_NEAR(mean, TruncatedMean(c.mean, c.sd, c.lower, c.upper),
                5.0 * sd / std::sqrt(n) + 1e-12)
        << c.mean << " " << c.sd << " [" << c.lower << ", " << c.upper << "]";
  }
  EXPECT_EQ(sample_truncated_normal(random, 0.3, 0.0, 0.0, 1.0), 0.3);
  EXPECT_EQ(sample_truncated_normal(random, 3.0, 0.0, 0.0, 1.0), 1.0);
}

}  // namespace
}  // namespace habanero::automode
