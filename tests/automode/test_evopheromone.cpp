#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "automode/evopheromone.h"
#include "design/evostick.h"
#include "core/error.h"
#include "core/random.h"

namespace habanero::automode {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Inputs

Rm41Input Empty() {
  Rm41Input in;
  in.proximity_angle = rm41_proximity_angles();
  return in;
}

// First input of colour rank k (G, B, R, Y, M, C) in the omnidirectional or the front block.
int Omni(int k) { return 11 + 4 * k; }
int Front(int k) { return 35 + 4 * k; }

// The expected 4 projections of one blob: the squashed length 2 / (1 + e^-x) - 1 equals
// tanh(x / 2), with x = 1 / (d_cm + 1) for a single blob.
std::array<double, 4> OneBlob(double angle, double distance_m) {
  const double length = std::tanh(0.5 / (distance_m * 100.0 + 1.0));
  std::array<double, 4> p{};
  const double directions[4] = {kPi / 4, 3 * kPi / 4, 5 * kPi / 4, 7 * kPi / 4};
  for (int d = 0; d < 4; ++d) p[d] = std::max(0.0, length * std::cos(angle - directions[d]));
  return p;
}

void ExpectOnlyNonZero(const NetworkInputs& x, const std::set<int>& allowed) {
  for (int j = 11; j < 59; ++j) {
    if (!allowed.count(j)) {
      EXPECT_EQ(x[j], 0.0) << "input " << j;
    }
  }
}

TEST(NetworkInputs, LayoutOfProximityGroundAndBias) {
  Rm41Input in = Empty();
  for (int i = 0; i < 8; ++i) in.proximity[i] = 0.1 * (i + 1);
  in.ground = 0.5;
  const NetworkInputs x = network_inputs(in);
  for (int i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(x[i], 0.1 * (i + 1));
  // RM 4.1 gives one filtered ground value: it fills the three ground inputs.
  EXPECT_EQ(x[8], 0.5);
  EXPECT_EQ(x[9], 0.5);
  EXPECT_EQ(x[10], 0.5);
  EXPECT_EQ(x[59], 1.0);
  EXPECT_EQ(x[60], 1.0);
  ExpectOnlyNonZero(x, {});
  EXPECT_EQ(kNetworkInputs, 61);
  EXPECT_EQ(kNetworkWeights, 427);
}

TEST(NetworkInputs, GreenBlobInFrontGivesTheExpectedProjections) {
  Rm41Input in = Empty();
  in.blobs.push_back({BlobColour::kGreen, 0.2, 0.10});
  const NetworkInputs x = network_inputs(in);
  const std::array<double, 4> expected = OneBlob(0.2, 0.10);
  // 0.2 rad is ahead-left: projections on pi/4 and 7pi/4 are positive, the rear ones clipped.
  EXPECT_NEAR(expected[0], 0.045423 * std::cos(0.2 - kPi / 4), 1e-6);
  EXPECT_GT(expected[3], 0.0);
  EXPECT_EQ(expected[1], 0.0);
  EXPECT_EQ(expected[2], 0.0);
  for (int d = 0; d < 4; ++d) {
    EXPECT_NEAR(x[Omni(0) + d], expected[d], 1e-15) << d;
    EXPECT_NEAR(x[Front(0) + d], expected[d], 1e-15) << d;
  }
  ExpectOnlyNonZero(x, {Omni(0), Omni(0) + 3, Front(0), Front(0) + 3});
}

TEST(NetworkInputs, ColoursComeInTheOrderGreenBlueRedYellowMagentaCyan) {
  const BlobColour order[6] = {BlobColour::kGreen,  BlobColour::kBlue,    BlobColour::kRed,
                               BlobColour::kYellow, BlobColour::kMagenta, BlobColour::kCyan};
  for (int k = 0; k < 6; ++k) {
    Rm41Input in = Empty();
    // Straight behind: only the projections on 3pi/4 and 5pi/4 are positive, and only omni.
    in.blobs.push_back({order[k], kPi, 0.2});
    const NetworkInputs x = network_inputs(in);
    const std::array<double, 4> expected = OneBlob(kPi, 0.2);
    EXPECT_NEAR(x[Omni(k) + 1], expected[1], 1e-15) << k;
    EXPECT_NEAR(x[Omni(k) + 2], expected[2], 1e-15) << k;
    EXPECT_GT(x[Omni(k) + 1], 0.0);
    ExpectOnlyNonZero(x, {Omni(k) + 1, Omni(k) + 2});
  }
}

TEST(NetworkInputs, BlobsOutsideFourAndAHalfToThirtyCentimetresAreIgnored) {
  Rm41Input in = Empty();
  in.blobs.push_back({BlobColour::kGreen, 0.0, 0.044});
  in.blobs.push_back({BlobColour::kGreen, 0.0, 0.301});
  in.blobs.push_back({BlobColour::kBlue, 1.0, 0.02});
  in.blobs.push_back({BlobColour::kMagenta, -1.0, 0.5});
  ExpectOnlyNonZero(network_inputs(in), {});

  // The limits themselves count, as in the modules.
  Rm41Input edge = Empty();
  edge.blobs.push_back({BlobColour::kRed, -kPi / 2, 0.30});
  const NetworkInputs x = network_inputs(edge);
  const std::array<double, 4> expected = OneBlob(-kPi / 2, 0.30);
  EXPECT_NEAR(x[Omni(2) + 2], expected[2], 1e-15);
  EXPECT_NEAR(x[Omni(2) + 3], expected[3], 1e-15);
  EXPECT_GT(x[Omni(2) + 3], 0.0);
}

TEST(NetworkInputs, FrontWindowExcludesABlobAtHalfARadian) {
  for (const double angle : {0.5, -0.5}) {
    Rm41Input in = Empty();
    in.blobs.push_back({BlobColour::kGreen, angle, 0.10});
    const NetworkInputs x = network_inputs(in);
    const std::array<double, 4> expected = OneBlob(angle, 0.10);
    for (int d = 0; d < 4; ++d) {
      EXPECT_NEAR(x[Omni(0) + d], expected[d], 1e-15);
      EXPECT_EQ(x[Front(0) + d], 0.0);
    }
    EXPECT_GT(x[Omni(0)] + x[Omni(0) + 3], 0.0);
  }
  // Just inside the window.
  Rm41Input in = Empty();
  in.blobs.push_back({BlobColour::kGreen, 0.25, 0.10});
  EXPECT_GT(network_inputs(in)[Front(0)], 0.0);
}

TEST(NetworkInputs, VectorsAddUpAndAreSquashedBelowOne) {
  // Opposite blobs cancel: a zero vector gives zero inputs, not NaN.
  Rm41Input opposite = Empty();
  opposite.blobs.push_back({BlobColour::kBlue, kPi / 2, 0.1});
  opposite.blobs.push_back({BlobColour::kBlue, -kPi / 2, 0.1});
  ExpectOnlyNonZero(network_inputs(opposite), {});

  // Twenty blobs at 4.5 cm straight ahead: |V| = 20 / 5.5, squashed to tanh(|V| / 2) < 1.
  Rm41Input crowd = Empty();
  for (int i = 0; i < 20; ++i) crowd.blobs.push_back({BlobColour::kYellow, 0.0, 0.045});
  const NetworkInputs x = network_inputs(crowd);
  const double length = std::tanh(10.0 / 5.5);
  EXPECT_NEAR(x[Omni(3)], length * std::cos(kPi / 4), 1e-12);
  EXPECT_NEAR(x[Omni(3) + 3], length * std::cos(kPi / 4), 1e-12);
  EXPECT_NEAR(x[Front(3)], length * std::cos(kPi / 4), 1e-12);
  EXPECT_LT(x[Omni(3)], std::cos(kPi / 4));
}

// ---------------------------------------------------------------------------------------------
// Outputs

// The weight that makes output o equal to `o` through the bias input alone.
double LogitFor(double o) { return std::log(o / (1.0 - o)) / kSigmoidSlope; }

TEST(NeuralNetwork, SigmoidIsNeatsSteepenedSigmoid) {
  NeuralNetwork net;
  net.weight(network_input::kBias, 0) = 1.0;
  net.weight(network_input::kBias, 1) = -0.5;
  net.weight(network_input::kGenomeBias, 1) = -0.5;
  const NetworkOutputs o = net.activate(network_inputs(Empty()));
  EXPECT_NEAR(o[0], 0.9927844345870342, 1e-15);
  EXPECT_NEAR(o[1], 1.0 - 0.9927844345870342, 1e-15);
  for (int i = 2; i < 7; ++i) EXPECT_EQ(o[i], 0.5);
}

TEST(NeuralNetwork, WeightsAreInputMajor) {
  NeuralNetwork net;
  net.weights[3 * kNetworkOutputs + 2] = 2.0;  // proximity 4 -> o2
  Rm41Input in = Empty();
  in.proximity[3] = 0.5;
  const NetworkOutputs o = net.activate(network_inputs(in));
  EXPECT_NEAR(o[2], 1.0 / (1.0 + std::exp(-kSigmoidSlope)), 1e-15);
  for (int i = 0; i < 7; ++i) {
    if (i != 2) {
      EXPECT_EQ(o[i], 0.5);
    }
  }
  EXPECT_EQ(net.weight(3, 2), 2.0);
}

TEST(NeuralController, MapsOutputsToWheelsAndUv) {
  using network_input::kBias;
  NeuralNetwork net;
  net.weight(kBias, 0) = 5.0;   // o0 ~ 1
  net.weight(kBias, 1) = -5.0;  // o1 ~ 0
  net.weight(kBias, 2) = LogitFor(0.25);
  net.weight(kBias, 3) = LogitFor(0.75);
  net.weight(kBias, 4) = 0.0;
  net.weight(kBias, 5) = 0.2;
  net.weight(kBias, 6) = 0.1;
  NeuralController controller(net);
  Rm41Output out;
  controller.step(Empty(), out);
  EXPECT_NEAR(out.left, 0.12, 1e-9);             // 12 cm/s x (1 - 0)
  EXPECT_NEAR(out.right, 0.12 * (-0.5), 1e-12);  // 12 cm/s x (0.25 - 0.75)
  EXPECT_EQ(out.uv_leds, 3);
  EXPECT_EQ(controller.state(), 0);

  net.weight(kBias, 0) = -5.0;
  net.weight(kBias, 1) = 5.0;
  net.weight(kBias, 6) = 0.3;
  NeuralController reverse(net);
  reverse.step(Empty(), out);
  EXPECT_NEAR(out.left, -0.12, 1e-9);
  EXPECT_EQ(out.uv_leds, 9);

  // A sensor drives a wheel: an obstacle on proximity 1 slows the left wheel to a stop.
  NeuralNetwork avoid;
  avoid.weight(network_input::kBias, 0) = 5.0;
  avoid.weight(network_input::kProximity + 0, 1) = 5.0;
  avoid.weight(network_input::kBias, 1) = -2.5;
  Rm41Input obstacle = Empty();
  obstacle.proximity[0] = 1.0;
  NeuralController(avoid).step(obstacle, out);
  EXPECT_NEAR(out.left, 0.12 * (1.0 - 1.0 / (1.0 + std::exp(-2.5 * kSigmoidSlope))), 1e-9);
  EXPECT_LT(out.left, 0.001);
  EXPECT_EQ(out.right, 0.0);
}

TEST(NeuralController, UvTiesGoToTheFirstOutput) {
  Rm41Output out;
  apply_network_outputs({0, 0, 0, 0, 0.7, 0.7, 0.7}, out);
  EXPECT_EQ(out.uv_leds, 0);
  apply_network_outputs({0, 0, 0, 0, 0.6, 0.7, 0.7}, out);
  EXPECT_EQ(out.uv_leds, 3);
  apply_network_outputs({0, 0, 0, 0, 0.7, 0.6, 0.7}, out);
  EXPECT_EQ(out.uv_leds, 0);
  apply_network_outputs({1, 0, 0, 1, 0.1, 0.2, 0.3}, out);
  EXPECT_EQ(out.left, 0.12);
  EXPECT_EQ(out.right, -0.12);
  EXPECT_EQ(out.uv_leds, 9);
}

// ---------------------------------------------------------------------------------------------
// Network file

class NetworkFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() /
        ("habanero-evo-test-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    // Emptied first: a run killed before TearDown leaves its files, which a test counts.
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  std::filesystem::path dir_;
};

std::string Header() { return "habanero-evopheromone-network 1\n"; }

// 427 weights, `per_line` per line, starting on line 2.
std::string Weights(int count, int per_line = 7) {
  std::string text;
  for (int w = 0; w < count; ++w) {
    text += std::to_string((w % 11) - 5) + ((w + 1) % per_line == 0 ? "\n" : " ");
  }
  return text + "\n";
}

std::string LoadError(const std::string& text) {
  try {
    parse_network(text, "net.txt");
  } catch (const core::UsageError& e) {
    return e.what();
  }
  return "no error";
}

TEST_F(NetworkFile, SaveLoadRoundTripIsExact) {
  core::RandomStream random(5, "test/network");
  NeuralNetwork net;
  for (double& w : net.weights) w = random.uniform(-5.0, 5.0);
  net.weights[0] = -5.0;
  net.weights[1] = 5.0;
  net.weights[2] = 1.0 / 3.0;
  net.weights[3] = 1e-300;
  net.weights[4] = -0.0;
  const std::filesystem::path path = dir_ / "best.net";
  save_network(path, net);
  EXPECT_EQ(load_network(path), net);
  // Atomic: only the final file is left.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_),
                          std::filesystem::directory_iterator()),
            1);
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "habanero-evopheromone-network 1");
}

TEST_F(NetworkFile, SaveRefusesWeightsThatCouldNotBeLoaded) {
  NeuralNetwork net;
  net.weights[10] = 5.5;
  EXPECT_THROW(save_network(dir_ / "bad.net", net), core::UsageError);
  net.weights[10] = std::nan("");
  EXPECT_THROW(save_network(dir_ / "bad.net", net), core::UsageError);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad.net"));
}

TEST_F(NetworkFile, CommentsBlankLinesAndAnyWhiteSpaceAreAccepted) {
  std::string text = "# an evolved network\n\n  " + Header() + "# weights\n";
  text += Weights(427, 5);
  text += "# end\n";
  const NeuralNetwork net = parse_network(text, "net.txt");
  EXPECT_EQ(net.weights[0], -5.0);
  EXPECT_EQ(net.weights[10], 5.0);
  EXPECT_EQ(net.weights[426], static_cast<double>((426 % 11) - 5));
  // Signs, exponents, a comment and a tab after the weights.
  std::string packed = Header() + "+1.5e0 -2.5 # two\t\n" + Weights(425, 425);
  const NeuralNetwork p = parse_network(packed, "net.txt");
  EXPECT_EQ(p.weights[0], 1.5);
  EXPECT_EQ(p.weights[1], -2.5);
}

TEST_F(NetworkFile, LoadErrorsNameTheFileLineAndRule) {
  const auto missing = dir_ / "absent.net";
  try {
    load_network(missing);
    ADD_FAILURE() << "no error";
  } catch (const core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("absent.net"));
    EXPECT_THAT(e.what(), HasSubstr("cannot open"));
  }

  // The file's name is in the message of load_network.
  const auto bad = Write("bad.net", Header() + "1 2 x\n");
  try {
    load_network(bad);
    ADD_FAILURE() << "no error";
  } catch (const core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad.string() + ":2: weight 3 (input 0, output 2): 'x' is "
                                                   "not a number"));
  }

  EXPECT_THAT(LoadError(""), HasSubstr("net.txt:1: missing the header"));
  EXPECT_THAT(LoadError("# only a comment\n\n"), HasSubstr("net.txt:2: missing the header"));
  EXPECT_THAT(LoadError("hello 1\n" + Weights(427)),
              HasSubstr("net.txt:1: expected the header 'habanero-evopheromone-network 1', "
                        "found 'hello'"));
  EXPECT_THAT(LoadError("0.5\n" + Weights(427)), HasSubstr("net.txt:1: expected the header"));
  EXPECT_THAT(LoadError("habanero-evopheromone-network 2\n" + Weights(427)),
              HasSubstr("net.txt:1: unsupported version '2'"));
  EXPECT_THAT(LoadError("habanero-evopheromone-network\n" + Weights(427)),
              HasSubstr("net.txt:1: the header must be"));

  // Line 2 holds weights 1-7; line 3 holds 8-14.
  EXPECT_THAT(LoadError(Header() + "0 0 0 0 0 0 0\n1 abc\n"),
              HasSubstr("net.txt:3: weight 9 (input 1, output 1): 'abc' is not a number"));
  EXPECT_THAT(LoadError(Header() + "0 0 0 0 0 0 0\n1.5x\n"),
              HasSubstr("net.txt:3: weight 8 (input 1, output 0): '1.5x' is not a number"));
  EXPECT_THAT(LoadError(Header() + "0 0 0 0 0 0 0\n1,5\n"), HasSubstr("'1,5' is not a number"));
  EXPECT_THAT(LoadError(Header() + "0\n0\nnan\n"),
              HasSubstr("net.txt:4: weight 3 (input 0, output 2): 'nan' is not finite"));
  EXPECT_THAT(LoadError(Header() + "-inf\n"), HasSubstr("net.txt:2: weight 1"));
  EXPECT_THAT(LoadError(Header() + "-inf\n"), HasSubstr("'-inf' is not finite"));
  EXPECT_THAT(LoadError(Header() + "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n0 5.0001\n"),
              HasSubstr("net.txt:4: weight 16 (input 2, output 1) = 5.0001 is out of [-5, 5]"));
  EXPECT_THAT(LoadError(Header() + "-7\n"), HasSubstr("net.txt:2: weight 1 (input 0, output 0) "
                                                      "= -7 is out of [-5, 5]"));

  // Counts: 61 lines of 7 weights are lines 2-62.
  EXPECT_THAT(LoadError(Header() + Weights(426)),
              HasSubstr("the file ends after 426 weights, 427 expected"));
  EXPECT_THAT(LoadError(Header() + Weights(426) + "# trailing\n"),
              HasSubstr("net.txt:63: the file ends after 426 weights"));
  EXPECT_THAT(LoadError(Header()), HasSubstr("net.txt:1: the file ends after 0 weights"));
  EXPECT_THAT(LoadError(Header() + Weights(427) + "0.25\n"),
              HasSubstr("net.txt:64: more than 427 weights: '0.25' would be weight 428"));
  EXPECT_THAT(LoadError(Header() + Weights(428)), HasSubstr("net.txt:63: more than 427 weights"));
  EXPECT_EQ(LoadError(Header() + Weights(427)), "no error");
}

// ---------------------------------------------------------------------------------------------
// EvoStick on a synthetic problem

// Cost = squared distance of the first `relevant` weights to a target at +-4, plus Gaussian
// noise drawn from the seed and the weights, so that a network and a seed always give the
// same cost, as a deterministic simulation does, while different networks on one seed get
// independent noise. The weights past `relevant` do not matter, as many weights of a network
// barely matter in a mission.
struct Synthetic {
  std::array<double, kNetworkWeights> target{};
  int relevant = kNetworkWeights;
  double noise = 5.0;

  explicit Synthetic(int relevant_weights = kNetworkWeights) : relevant(relevant_weights) {
    core::RandomStream random(99, "test/target");
    for (double& t : target) t = random.bernoulli(0.5) ? 4.0 : -4.0;
  }
  double distance(const NeuralNetwork& net) const {
    double d = 0.0;
    for (int w = 0; w < relevant; ++w) {
      d += (net.weights[w] - target[w]) * (net.weights[w] - target[w]);
    }
    return d;
  }
  double cost(const NetworkEvaluation& e) const {
    const std::string_view bytes(reinterpret_cast<const char*>(e.network->weights.data()),
                                 sizeof(e.network->weights));
    return distance(*e.network) +
           noise * core::RandomStream(core::fnv1a64(bytes) ^ e.seed).gaussian();
  }
  std::vector<double> operator()(const std::vector<NetworkEvaluation>& batch) const {
    std::vector<double> costs;
    for (const NetworkEvaluation& e : batch) costs.push_back(cost(e));
    return costs;
  }
};

EvoStickOptions Options(std::int64_t budget, std::uint64_t seed) {
  EvoStickOptions o;
  o.max_evaluations = budget;
  o.seed = seed;
  return o;
}

void ExpectSameRun(const EvoStickResult& a, const EvoStickResult& b) {
  EXPECT_EQ(a.log, b.log);
  EXPECT_EQ(a.summaries, b.summaries);
  EXPECT_EQ(a.individuals, b.individuals);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best_id, b.best_id);
  EXPECT_EQ(a.best_mean_cost, b.best_mean_cost);
  EXPECT_EQ(a.final_ids, b.final_ids);
  EXPECT_EQ(a.evaluations_used, b.evaluations_used);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
}

TEST(EvoStick, ImprovesALotOnASyntheticProblemWithinASmallBudget) {
  // 20 weights matter: generation 0 (weights in [-1, 1]) is about 20 x (16 + 1/3) ~ 330 away.
  const Synthetic problem(20);
  const EvoStickResult r = evostick(Options(20000, 3), problem);
  ASSERT_EQ(r.generations, 20);
  const double start = r.summaries.front().best_mean_cost;
  const double end = problem.distance(r.best);
  EXPECT_GT(start, 200.0);
  EXPECT_LT(end, 0.2 * start);
  // Elitism: the best mean never worsens by more than the noise of a 10-seed mean allows
  // (the seeds change each generation, the clones do not).
  for (std::size_t g = 1; g < r.summaries.size(); ++g) {
    EXPECT_LT(r.summaries[g].best_mean_cost, r.summaries[g - 1].best_mean_cost + 10.0) << g;
  }
  EXPECT_LT(r.summaries.back().mean_cost, 0.5 * r.summaries.front().mean_cost);
  EXPECT_THAT(r.brief_report(), HasSubstr("20 generations, 20000/20000 evaluations"));
}

TEST(EvoStick, ClimbsTheFullSphereAtEvoSticksPace) {
  // All 427 weights matter. Perturbing every weight by U[-1, 1] adds 427/3 ~ 142 to the
  // squared distance on average, so only lucky mutants improve, and by tens per generation:
  // EvoStick's pace in a space where every weight counts. The paper's budget (100 000 runs,
  // 100 generations) takes the best from ~6700 to about 3900.
  const Synthetic problem;
  const EvoStickResult r = evostick(Options(100000, 3), problem);
  ASSERT_EQ(r.generations, 100);
  const double start = r.summaries.front().best_mean_cost;
  EXPECT_GT(start, 6000.0);
  EXPECT_LT(problem.distance(r.best), 0.7 * start);
  for (int g = 10; g < 100; g += 10) {
    EXPECT_LT(r.summaries[g].mean_cost, r.summaries[g - 10].mean_cost) << g;
  }
}

TEST(EvoStick, BudgetIsNeverExceeded) {
  for (const std::int64_t budget : {1000, 1999, 2000, 2001, 5432}) {
    std::int64_t calls = 0;
    const Synthetic problem;
    const EvoStickResult r =
        evostick(Options(budget, 4), [&](const std::vector<NetworkEvaluation>& batch) {
          calls += static_cast<std::int64_t>(batch.size());
          return problem(batch);
        });
    EXPECT_LE(r.evaluations_used, budget);
    EXPECT_EQ(calls, r.evaluations_used);
    EXPECT_EQ(static_cast<std::int64_t>(r.log.size()), r.evaluations_used);
    // Whole generations of 100 x 10 runs, as many as fit.
    EXPECT_EQ(r.evaluations_used, budget / 1000 * 1000);
    EXPECT_EQ(r.generations, budget / 1000);
    EXPECT_THAT(r.stop_reason, HasSubstr("budget exhausted"));
    EXPECT_EQ(r.summaries.back().evaluations_total, r.evaluations_used);
  }
  EvoStickOptions small = Options(95, 4);
  small.population = 7;
  small.elites = 2;
  small.seeds_per_generation = 3;
  const EvoStickResult r = evostick(small, Synthetic());
  EXPECT_EQ(r.evaluations_used, 84);  // 4 generations of 21
  EXPECT_EQ(r.summaries.size(), 4u);

  EvoStickOptions capped = Options(10000, 4);
  capped.max_generations = 3;
  const EvoStickResult c = evostick(capped, Synthetic());
  EXPECT_EQ(c.evaluations_used, 3000);
  EXPECT_THAT(c.stop_reason, HasSubstr("limit of 3 generations"));
}

TEST(EvoStick, SameSeedSameRunOtherSeedOtherRun) {
  const Synthetic problem;
  const EvoStickResult a = evostick(Options(3000, 8), problem);
  const EvoStickResult b = evostick(Options(3000, 8), problem);
  ExpectSameRun(a, b);
  const EvoStickResult c = evostick(Options(3000, 9), problem);
  EXPECT_NE(a.log, c.log);
  EXPECT_NE(a.best, c.best);
}

TEST(EvoStick, BatchEvaluationOrderAndThreadsDoNotChangeTheRun) {
  const Synthetic problem;
  const EvoStickResult sequential = evostick(Options(4000, 10), problem);
  core::RandomStream shuffle(1, "test/shuffle");
  const NetworkEvaluator threaded = [&](const std::vector<NetworkEvaluation>& batch) {
    // Two workers take the evaluations in a shuffled order; results go back by index.
    std::vector<std::size_t> order(batch.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[shuffle.below(i)]);
    std::vector<double> costs(batch.size());
    auto work = [&](std::size_t first) {
      for (std::size_t k = first; k < order.size(); k += 2)
        costs[order[k]] = problem.cost(batch[order[k]]);
    };
    std::thread other(work, 1);
    work(0);
    other.join();
    return costs;
  };
  ExpectSameRun(sequential, evostick(Options(4000, 10), threaded));
}

TEST(EvoStick, GenerationsFollowEvoStick) {
  EvoStickOptions options = Options(5000, 12);
  const Synthetic problem;
  // Every network the run sends, by id: a clone must come back with its parent's weights.
  std::map<int, NeuralNetwork> networks;
  std::vector<std::vector<NetworkEvaluation>> batches;
  std::vector<std::vector<NeuralNetwork>> generation_networks;
  const EvoStickResult r = evostick(options, [&](const std::vector<NetworkEvaluation>& batch) {
    batches.push_back(batch);
    generation_networks.emplace_back();
    for (const NetworkEvaluation& e : batch) {
      const auto [it, inserted] = networks.emplace(e.individual_id, *e.network);
      if (!inserted) {
        EXPECT_EQ(it->second, *e.network) << "id " << e.individual_id;
      }
      generation_networks.back().push_back(*e.network);
    }
    return problem(batch);
  });
  ASSERT_EQ(r.generations, 5);
  ASSERT_EQ(batches.size(), 5u);

  // Generation 0: weights U[-1, 1].
  for (const NeuralNetwork& net : generation_networks[0]) {
    for (const double w : net.weights) EXPECT_LE(std::abs(w), 1.0);
  }

  double sum = 0.0, sum_squares = 0.0;
  std::int64_t samples = 0;
  std::set<std::uint64_t> all_seeds;
  for (int g = 0; g < 5; ++g) {
    const std::vector<NetworkEvaluation>& batch = batches[g];
    const GenerationSummary& s = r.summaries[g];
    ASSERT_EQ(batch.size(), 1000u);
    // 10 distinct seeds, shared by every individual of the generation.
    ASSERT_EQ(s.seeds.size(), 10u);
    EXPECT_EQ(std::set<std::uint64_t>(s.seeds.begin(), s.seeds.end()).size(), 10u);
    std::map<int, std::vector<std::uint64_t>> seeds_by_id;
    std::map<int, double> cost_sum;
    for (std::size_t e = 0; e < batch.size(); ++e) {
      EXPECT_EQ(batch[e].generation, g);
      seeds_by_id[batch[e].individual_id].push_back(batch[e].seed);
      cost_sum[batch[e].individual_id] += r.log[g * 1000 + e].cost;
    }
    ASSERT_EQ(seeds_by_id.size(), 100u);
    for (const auto& [id, seeds] : seeds_by_id) EXPECT_EQ(seeds, s.seeds) << id;
    for (const std::uint64_t seed : s.seeds) EXPECT_TRUE(all_seeds.insert(seed).second);
    // Fitness is the mean over the generation's seeds, and the ranking sorts it.
    EXPECT_NEAR(s.best_mean_cost, cost_sum[s.best_id] / 10.0, 1e-9);
    for (std::size_t k = 1; k < s.ranking.size(); ++k) {
      EXPECT_LE(cost_sum[s.ranking[k - 1]], cost_sum[s.ranking[k]] + 1e-9);
    }
    if (g == 0) continue;

    // The 20 best of the previous generation come back first, unchanged (same ids).
    const GenerationSummary& previous = r.summaries[g - 1];
    const std::set<int> top(previous.ranking.begin(), previous.ranking.begin() + 20);
    for (int p = 0; p < 100; ++p) {
      const int id = batch[p * 10].individual_id;
      if (p < 20) {
        EXPECT_EQ(id, previous.ranking[p]);
        continue;
      }
      // The other 80 are new mutants of one of those 20.
      const auto record = std::find_if(r.individuals.begin(), r.individuals.end(),
                                       [&](const IndividualRecord& i) { return i.id == id; });
      ASSERT_NE(record, r.individuals.end());
      EXPECT_EQ(record->generation, g);
      ASSERT_TRUE(top.count(record->parent_id)) << "parent " << record->parent_id;
      const NeuralNetwork& parent = networks.at(record->parent_id);
      const NeuralNetwork& child = generation_networks[g][p * 10];
      for (int w = 0; w < kNetworkWeights; ++w) {
        const double d = child.weights[w] - parent.weights[w];
        EXPECT_LE(std::abs(child.weights[w]), kWeightBound);
        if (std::abs(child.weights[w]) == kWeightBound) continue;  // clamped
        EXPECT_LE(std::abs(d), 1.0);
        EXPECT_NE(d, 0.0);  // every weight is perturbed
        sum += d;
        sum_squares += d * d;
        ++samples;
      }
    }
  }
  // U[-1, 1] noise: mean 0, variance 1/3 (a unit Gaussian would give 1), over ~136000 draws.
  ASSERT_GT(samples, 100000);
  const double mean = sum / static_cast<double>(samples);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sum_squares / static_cast<double>(samples) - mean * mean, 1.0 / 3.0, 0.01);

  // Ids: 100 initial, then 80 new per generation.
  EXPECT_EQ(r.individuals.size(), 100u + 4 * 80u);
  EXPECT_EQ(r.final_ids.front(), r.best_id);
  EXPECT_EQ(r.final_population.front(), r.best);
  EXPECT_EQ(networks.at(r.best_id), r.best);
}

TEST(EvoStick, MutationProbabilityPerturbsOnlySomeWeights) {
  EvoStickOptions options = Options(2000, 13);
  options.mutation_probability = 0.1;
  std::vector<std::vector<NeuralNetwork>> gens;
  std::map<int, NeuralNetwork> networks;
  const Synthetic problem;
  const EvoStickResult r = evostick(options, [&](const std::vector<NetworkEvaluation>& batch) {
    for (const NetworkEvaluation& e : batch) networks.emplace(e.individual_id, *e.network);
    return problem(batch);
  });
  std::int64_t changed = 0, total = 0;
  for (const IndividualRecord& i : r.individuals) {
    if (i.generation != 1) continue;
    const NeuralNetwork& child = networks.at(i.id);
    const NeuralNetwork& parent = networks.at(i.parent_id);
    for (int w = 0; w < kNetworkWeights; ++w) {
      changed += child.weights[w] != parent.weights[w];
      ++total;
    }
  }
  EXPECT_EQ(total, 80 * 427);
  EXPECT_NEAR(static_cast<double>(changed) / static_cast<double>(total), 0.1, 0.01);
}

TEST(EvoStick, ResumeByReplayAfterAnInterruption) {
  const Synthetic problem;
  const EvoStickOptions options = Options(4000, 14);
  const EvoStickResult uninterrupted = evostick(options, problem);
  for (const std::int64_t stop_after : {1, 999, 1000, 2345, 3999}) {
    // The caller's journal: completed evaluations, recorded as they finish (here in reverse
    // batch order), until the run is killed in the middle of a batch.
    std::vector<NetworkEvaluationRecord> journal;
    const NetworkEvaluator dying = [&](const std::vector<NetworkEvaluation>& batch) {
      std::vector<double> costs(batch.size());
      for (std::size_t i = batch.size(); i-- > 0;) {
        if (static_cast<std::int64_t>(journal.size()) == stop_after) throw core::Interrupted();
        costs[i] = problem.cost(batch[i]);
        journal.push_back({batch[i].generation, batch[i].individual_id, batch[i].seed, costs[i]});
      }
      return costs;
    };
    EXPECT_THROW(evostick(options, dying), core::Interrupted);
    ASSERT_EQ(static_cast<std::int64_t>(journal.size()), stop_after);

    std::int64_t live = 0;
    NetworkReplayEvaluator replay(journal, [&](const std::vector<NetworkEvaluation>& batch) {
      live += static_cast<std::int64_t>(batch.size());
      return problem(batch);
    });
    const EvoStickResult resumed = evostick(options, replay.evaluator());
    ExpectSameRun(uninterrupted, resumed);
    EXPECT_EQ(replay.replayed(), stop_after);
    EXPECT_EQ(replay.unused(), 0);
    EXPECT_EQ(live, uninterrupted.evaluations_used - stop_after);
    EXPECT_EQ(replay.evaluated_live(), live);
  }
}

TEST(EvoStick, ResumeAfterTheProgressCallbackStopsTheRun) {
  const Synthetic problem;
  const EvoStickOptions options = Options(5000, 15);
  const EvoStickResult uninterrupted = evostick(options, problem);
  std::vector<int> reported;
  const EvoStickResult stopped = evostick(options, problem, [&](const GenerationSummary& s) {
    reported.push_back(s.generation);
    return s.generation < 1;
  });
  EXPECT_TRUE(stopped.stopped_by_callback);
  EXPECT_THAT(stopped.stop_reason, HasSubstr("progress callback"));
  EXPECT_EQ(reported, (std::vector<int>{0, 1}));
  EXPECT_EQ(stopped.evaluations_used, 2000);
  ASSERT_LE(stopped.log.size(), uninterrupted.log.size());
  EXPECT_TRUE(std::equal(stopped.log.begin(), stopped.log.end(), uninterrupted.log.begin()));
  EXPECT_EQ(stopped.summaries[1], uninterrupted.summaries[1]);

  NetworkReplayEvaluator replay(stopped.log, problem);
  ExpectSameRun(uninterrupted, evostick(options, replay.evaluator()));
  EXPECT_EQ(replay.replayed(), 2000);
  EXPECT_EQ(replay.unused(), 0);
}

TEST(EvoStick, OptionsAreValidatedWithTheFieldName) {
  auto message = [](EvoStickOptions o) -> std::string {
    try {
      validate(o);
    } catch (const core::UsageError& e) {
      return e.what();
    }
    return "valid";
  };
  EXPECT_EQ(message(Options(1000, 1)), "valid");
  EXPECT_THAT(message(Options(999, 1)), HasSubstr("max_evaluations = 999 is below one generation"));
  EXPECT_THAT(message(Options(0, 1)), HasSubstr("max_evaluations = 0"));
  EvoStickOptions o = Options(1000, 1);
  o.elites = 0;
  EXPECT_THAT(message(o), HasSubstr("elites = 0 must be in [1, population - 1 = 99]"));
  o.elites = 100;
  EXPECT_THAT(message(o), HasSubstr("elites = 100"));
  o = Options(1000, 1);
  o.population = 1;
  EXPECT_THAT(message(o), HasSubstr("population = 1 must be >= 2"));
  o = Options(1000, 1);
  o.seeds_per_generation = 0;
  EXPECT_THAT(message(o), HasSubstr("seeds_per_generation = 0"));
  o = Options(1000, 1);
  o.mutation_amplitude = -1.0;
  EXPECT_THAT(message(o), HasSubstr("mutation_amplitude = -1"));
  o = Options(1000, 1);
  o.mutation_probability = 1.5;
  EXPECT_THAT(message(o), HasSubstr("mutation_probability = 1.5 out of range [0, 1]"));
  o = Options(1000, 1);
  o.initial_weight_amplitude = 6.0;
  EXPECT_THAT(message(o), HasSubstr("initial_weight_amplitude = 6"));
  o = Options(1000, 1);
  o.max_generations = -1;
  EXPECT_THAT(message(o), HasSubstr("max_generations = -1"));
  EXPECT_THROW(evostick(Options(999, 1), Synthetic()), core::UsageError);
}

TEST(EvoStick, EvaluatorErrorsAreReported) {
  const NetworkEvaluator short_batch = [](const std::vector<NetworkEvaluation>& batch) {
    return std::vector<double>(batch.size() - 1, 0.0);
  };
  try {
    evostick(Options(1000, 1), short_batch);
    ADD_FAILURE() << "no error";
  } catch (const core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("returned 999 costs for 1000 evaluations"));
  }
  const NetworkEvaluator nan_cost = [](const std::vector<NetworkEvaluation>& batch) {
    std::vector<double> costs(batch.size(), 1.0);
    costs[17] = std::nan("");
    return costs;
  };
  try {
    evostick(Options(1000, 1), nan_cost);
    ADD_FAILURE() << "no error";
  } catch (const core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("non-finite cost nan for individual 2 on seed"));
  }
  const std::vector<NetworkEvaluationRecord> conflicting = {{0, 1, 7, 1.0}, {0, 1, 7, 2.0}};
  EXPECT_THROW(NetworkReplayEvaluator(conflicting, Synthetic()), core::UsageError);
  NetworkReplayEvaluator no_live({{0, 1, 7, 1.0}}, {});
  NeuralNetwork net;
  EXPECT_EQ(no_live({{1, 0, 7, &net}}), std::vector<double>{1.0});
  EXPECT_THROW(no_live({{2, 0, 7, &net}}), core::UsageError);
}

}  // namespace
}  // namespace habanero::automode
