#pragma once
// EvoPheromone (docs/original.md §8; Salman et al. 2024, Methods): a fully connected feed-forward
// network without hidden layer, read from RM 4.1 and writing RM 4.1, and EvoStick (Francesca
// et al., "AutoMoDe: a novel approach to the automatic design of control software for robot
// swarms", Swarm Intelligence 8, 2014), the elitist neuroevolution that tunes its weights.
// Simulation runs are delegated to the caller in batches, as iterated_race.h does.
//
// The network (NeuralNetwork): 61 inputs x_j, 7 outputs o_i = 1 / (1 + exp(-4.924273 s_i)),
// s_i = sum_j w(j, i) x_j, 427 weights in [-5, 5]. The inputs, in this order:
//
//   index   input
//   0-7     proximity prox_1..prox_8 in [0, 1] (RM 4.1 sensor order, Rm41Input::proximity)
//   8-10    ground: RM 4.1's single filtered value (0, 0.5, 1), repeated three times
//   11-34   omnidirectional colour vectors, for G, B, R, Y, M, C in this order, 4 inputs each
//   35-58   the same within the front window |angle| <= 0.26 rad, same colour order
//   59      constant 1 (the original controller's "bias unit", its last input)
//   60      constant 1 (the NEAT genome's own bias node)
//
// Why the ground is repeated: RM 4.1 hands the control software one filtered ground value
// (the 15-reading majority filter of docs/original.md §1), and Rm41Input carries only that value.
// The original controller (ARGoS3-NEAT NeuralNetworkRM4Dot0) also fed the RM's filtered value
// to all three ground inputs, but replaced a grey reading by a random recorded grey sample per
// sensor; that resampling is not reproduced (it injects noise the robot's RM does not have).
//
// Why two constant inputs: the paper and docs/original.md §8 count 61 inputs and 427 = 61 x 7
// weights, but the inputs they list (8 + 3 + 24 + 24 + bias) are 60, the size of the original
// controller's input array (NeuralNetworkRM4Dot0's m_inputs[60], its last entry a constant 1).
// The 61st is taken to be the bias node that NEAT start genomes add to the sensor nodes (an
// inference: the original start genome was not found), so the original had two inputs that
// are always 1. Both are kept
// so that a network is the paper's 427 weights with the original's input order. Their effective
// bias is w(59, i) + w(60, i), in [-10, 10].
//
// Colour vector of colour c (indices 11 + 4k .. 14 + 4k, k the colour's rank in G, B, R, Y, M,
// C): V = sum over blobs of c between 4.5 and 30 cm (and, for 35-58, |angle| <= 0.26 rad) of
// (1 / (d_cm + 1), angle) as polar vectors (automode::attraction, the same sum the Go-to-Colour
// module uses); if V != 0 it is rescaled to length 2 / (1 + exp(-|V|)) - 1; its projections on
// the unit vectors at pi/4, 3pi/4, 5pi/4, 7pi/4 (front-left, back-left, back-right, front-right),
// clipped at 0, are the 4 inputs. At most two of them are non-zero. The original code projected
// cyan on -pi/4, pi/4, 3pi/4, 5pi/4 (an index slip, i - 32 for i - 31); every colour here uses
// the directions of docs/original.md §8.
//
// Outputs: o0..o3 are mapped linearly from [0, 1] to [0, 0.12] m/s (12 cm/s) and the wheels are
// left = o0 - o1, right = o2 - o3, so each is in [-0.12, 0.12] m/s. The UV module shows 0, 3 or
// 9 LEDs as o4, o5 or o6 is the largest; ties go to the first, as in the original's if-chain.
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
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "automode/controller.h"
#include "automode/rm41.h"

namespace habanero::automode {

inline constexpr int kNetworkInputs = 61;
inline constexpr int kNetworkOutputs = 7;
inline constexpr int kNetworkWeights = kNetworkInputs * kNetworkOutputs;  // 427
/// Weights are kept in [-kWeightBound, kWeightBound] (NEAT weight_lower/upper_bound of EvoStick).
inline constexpr double kWeightBound = 5.0;
/// Slope of NEAT's "steepened" sigmoid (Stanley & Miikkulainen 2002, NEAT's fsigmoid).
inline constexpr double kSigmoidSlope = 4.924273;

/// Positions in the input vector (see the file comment).
namespace network_input {
inline constexpr int kProximity = 0;     ///< 8 inputs
inline constexpr int kGround = 8;        ///< 3 inputs
inline constexpr int kOmniColour = 11;   ///< 6 colours x 4 directions
inline constexpr int kFrontColour = 35;  ///< 6 colours x 4 directions
inline constexpr int kBias = 59;         ///< constant 1
inline constexpr int kGenomeBias = 60;   ///< constant 1
}  // namespace network_input

/// Colour order of the colour inputs: G, B, R, Y, M, C.
inline constexpr std::array<BlobColour, 6> kNetworkColours = {
    BlobColour::kGreen,  BlobColour::kBlue,    BlobColour::kRed,
    BlobColour::kYellow, BlobColour::kMagenta, BlobColour::kCyan};

using NetworkInputs = std::array<double, kNetworkInputs>;
using NetworkOutputs = std::array<double, kNetworkOutputs>;

struct NeuralNetwork {
  /// Input-major: weights[input * kNetworkOutputs + output], the order of the original genome's
  /// connection genes and of the network file.
  std::array<double, kNetworkWeights> weights{};

  double& weight(int input, int output) { return weights[input * kNetworkOutputs + output]; }
  double weight(int input, int output) const { return weights[input * kNetworkOutputs + output]; }
  /// o_i = 1 / (1 + exp(-4.924273 sum_j w(j, i) x_j)).
  NetworkOutputs activate(const NetworkInputs& x) const;

  friend bool operator==(const NeuralNetwork&, const NeuralNetwork&) = default;
};

/// The 61 inputs built from RM 4.1 (file comment).
NetworkInputs network_inputs(const Rm41Input& in);
/// Wheels and UV from the 7 outputs (file comment).
void apply_network_outputs(const NetworkOutputs& o, Rm41Output& out);

/// Runs a network at every control step. Stateless: the network has no memory and no noise.
class NeuralController : public Controller {
 public:
  explicit NeuralController(const NeuralNetwork& network) : network_(network) {}
  void step(const Rm41Input& in, Rm41Output& out) override;
  const NeuralNetwork& network() const { return network_; }

 private:
  NeuralNetwork network_;
};

/// The network file: a first line `habanero-evopheromone-network 1`, then the 427 weights in
/// input-major order, separated by any white space; `#` starts a comment that runs to the end
/// of the line. save_network writes one line per input (its 7 weights, outputs o0..o6) with a
/// comment naming the input, shortest round-trip decimal notation.
inline constexpr const char* kNetworkFileHeader = "habanero-evopheromone-network";
inline constexpr int kNetworkFileVersion = 1;

/// Writes atomically (core::AtomicFile). Throws core::UsageError on an I/O failure or a weight
/// outside [-5, 5] or non-finite (such a file could not be loaded back).
void save_network(const std::filesystem::path& path, const NeuralNetwork& network);
/// Throws core::UsageError "file:line: ..." naming the first problem: missing or wrong header
/// or version, a token that is not a number, a NaN or infinite value, a weight outside
/// [-5, 5], fewer or more than 427 weights.
NeuralNetwork load_network(const std::filesystem::path& path);
/// The same parser on text in memory; `name` stands for the file in messages.
NeuralNetwork parse_network(const std::string& text, const std::string& name);

// ---------------------------------------------------------------------------------------------
// EvoStick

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
