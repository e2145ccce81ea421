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
#include "core/format.h"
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

}  // namespace habanero::automode
