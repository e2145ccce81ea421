#include "core/format.h"
#include "automode/replay.h"
#include "automode/evopheromone.h"

#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>

#include "automode/modules.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/random.h"

namespace habanero::automode {

using core::UsageError;

namespace {

std::string number(double v) { return core::shortest_number(v); }

// Writes the 4 clipped projections of a colour vector, after the squashing of docs/original.md §8:
// the direction is kept and the length |V| becomes 2 / (1 + e^-|V|) - 1, in [0, 1).
void colour_inputs(Eigen::Vector2d v, double* x) {
  const double length = v.norm();
  if (length > 0.0) v *= (2.0 / (1.0 + std::exp(-length)) - 1.0) / length;
  for (int d = 0; d < 4; ++d) {
    const double direction = (2 * d + 1) * std::numbers::pi / 4;
    const double projection = v.x() * std::cos(direction) + v.y() * std::sin(direction);
    x[d] = projection > 0.0 ? projection : 0.0;
  }
}

const char* colour_name(int k) {
  static constexpr const char* kNames[6] = {"green", "blue", "red", "yellow", "magenta", "cyan"};
  return kNames[k];
}

// Named for the comments of the network file.
std::string input_name(int j) {
  static constexpr const char* kDirections[4] = {"pi/4", "3pi/4", "5pi/4", "7pi/4"};
  using namespace network_input;
  if (j < kGround) return "proximity " + std::to_string(j + 1);
  if (j < kOmniColour) return "ground " + std::to_string(j - kGround + 1);
  if (j < kBias) {
    const bool front = j >= kFrontColour;
    const int k = j - (front ? kFrontColour : kOmniColour);
    return std::string(colour_name(k / 4)) + (front ? " front " : " omni ") + kDirections[k % 4];
  }
  return j == kBias ? "bias" : "genome bias";
}

std::string weight_label(int index) {
  return "weight " + std::to_string(index + 1) + " (input " +
         std::to_string(index / kNetworkOutputs) + ", output " +
         std::to_string(index % kNetworkOutputs) + ")";
}

[[noreturn]] void fail_option(const std::string& field, const std::string& value,
                              const std::string& rule) {
  throw UsageError("evostick: " + field + " = " + value + " " + rule);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Network

NetworkOutputs NeuralNetwork::activate(const NetworkInputs& x) const {
  NetworkOutputs o{};
  for (int i = 0; i < kNetworkOutputs; ++i) {
    double s = 0.0;
    for (int j = 0; j < kNetworkInputs; ++j) s += weight(j, i) * x[j];
    o[i] = 1.0 / (1.0 + std::exp(-kSigmoidSlope * s));
  }
  return o;
}

NetworkInputs network_inputs(const Rm41Input& in) {
  using namespace network_input;
  NetworkInputs x{};
  for (int i = 0; i < 8; ++i) x[kProximity + i] = in.proximity[i];
  for (int i = 0; i < 3; ++i) x[kGround + i] = in.ground;
  for (int k = 0; k < static_cast<int>(kNetworkColours.size()); ++k) {
    const BlobColour c = kNetworkColours[k];
    colour_inputs(attraction(in, c, FieldOfView::kOmnidirectional), &x[kOmniColour + 4 * k]);
    colour_inputs(attraction(in, c, FieldOfView::kFront), &x[kFrontColour + 4 * k]);
  }
  x[kBias] = 1.0;
  x[kGenomeBias] = 1.0;
  return x;
}

void apply_network_outputs(const NetworkOutputs& o, Rm41Output& out) {
  out.left = kMaxWheelSpeed * (o[0] - o[1]);
  out.right = kMaxWheelSpeed * (o[2] - o[3]);
  if (o[4] >= o[5] && o[4] >= o[6]) {
    out.uv_leds = 0;
  } else if (o[5] >= o[6]) {
    out.uv_leds = 3;
  } else {
    out.uv_leds = 9;
  }
}

void NeuralController::step(const Rm41Input& in, Rm41Output& out) {
  apply_network_outputs(network_.activate(network_inputs(in)), out);
}

// ---------------------------------------------------------------------------------------------
// Network file

void save_network(const std::filesystem::path& path, const NeuralNetwork& network) {
  for (int w = 0; w < kNetworkWeights; ++w) {
    const double v = network.weights[w];
    if (!std::isfinite(v) || std::abs(v) > kWeightBound) {
      throw UsageError("cannot write '" + path.string() + "': " + weight_label(w) + " = " +
                       number(v) + " is not a finite value in [-5, 5]");
    }
  }
  core::AtomicFile file(path);
  std::ostream& out = file.stream();
  out << kNetworkFileHeader << ' ' << kNetworkFileVersion << '\n'
      << "# EvoPheromone network (automode/evopheromone.h): 61 inputs x 7 outputs, weights in\n"
      << "# [-5, 5]. One line per input; columns o0 o1 (left wheel + -), o2 o3 (right wheel + -),\n"
      << "# o4 o5 o6 (UV 0, 3, 9 LEDs).\n";
  for (int j = 0; j < kNetworkInputs; ++j) {
    for (int i = 0; i < kNetworkOutputs; ++i) {
      out << (i == 0 ? "" : " ") << number(network.weight(j, i));
    }
    out << "  # " << j << ": " << input_name(j) << '\n';
  }
  file.commit();
}

NeuralNetwork parse_network(const std::string& text, const std::string& name) {
  const std::string expected_header =
      std::string(kNetworkFileHeader) + " " + std::to_string(kNetworkFileVersion);
  NeuralNetwork network;
  bool header_seen = false;
  int count = 0;
  int line_number = 0;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    ++line_number;
    const std::string where = name + ":" + std::to_string(line_number) + ": ";
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream tokens(line);
    std::vector<std::string> words{std::istream_iterator<std::string>(tokens),
                                   std::istream_iterator<std::string>()};
    if (words.empty()) continue;
    if (!header_seen) {
      if (words[0] != kNetworkFileHeader) {
        throw UsageError(where + "expected the header '" + expected_header + "', found '" +
                         words[0] + "'");
      }
      if (words.size() != 2) {
        throw UsageError(where + "the header must be '" + expected_header + "' alone on its line");
      }
      if (words[1] != std::to_string(kNetworkFileVersion)) {
        throw UsageError(where + "unsupported version '" + words[1] + "' (this program reads " +
                         expected_header + ")");
      }
      header_seen = true;
      continue;
    }
    for (const std::string& word : words) {
      if (count == kNetworkWeights) {
        throw UsageError(where + "more than 427 weights: '" + word + "' would be weight " +
                         std::to_string(count + 1));
      }
      // std::from_chars rejects a leading '+', which people write.
      std::string_view digits(word);
      if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-') digits.remove_prefix(1);
      double value = 0.0;
      const auto [end, error] =
          std::from_chars(digits.data(), digits.data() + digits.size(), value);
      if (error != std::errc() || end != digits.data() + digits.size()) {
        throw UsageError(where + weight_label(count) + ": '" + word + "' is not a number");
      }
      if (!std::isfinite(value)) {
        throw UsageError(where + weight_label(count) + ": '" + word + "' is not finite");
      }
      if (std::abs(value) > kWeightBound) {
        throw UsageError(where + weight_label(count) + " = " + word + " is out of [-5, 5]");
      }
      network.weights[count++] = value;
    }
  }
  const std::string at_end = name + ":" + std::to_string(std::max(line_number, 1)) + ": ";
  if (!header_seen) throw UsageError(at_end + "missing the header '" + expected_header + "'");
  if (count != kNetworkWeights) {
    throw UsageError(at_end + "the file ends after " + std::to_string(count) +
                     " weights, 427 expected (61 inputs x 7 outputs)");
  }
  return network;
}

NeuralNetwork load_network(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("cannot read network '" + path.string() + "': cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw UsageError("cannot read network '" + path.string() + "': I/O error");
  return parse_network(text.str(), path.string());
}

// ---------------------------------------------------------------------------------------------
// EvoStick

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
