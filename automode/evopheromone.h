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
// EvoStick, the evolution that tunes the weights, is design/evostick.h.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "automode/controller.h"
#include "robots/epuck/rm41.h"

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

}  // namespace habanero::automode
