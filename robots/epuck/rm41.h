#pragma once
// Reference model RM 4.1 (docs/original.md §1): the robot's control interface, the only view
// the control software has of a robot. Every fidelity profile fills the same Rm41Input and
// reads the same Rm41Output, so one controller runs in any of them (and, in principle, on the
// robot). The RM 4.1 ground filter is here too: both profiles' ground sensors go through it.
#include <array>
#include <cstddef>
#include <vector>

namespace habanero::epuck {

/// Colours the omnidirectional camera reports (RM 4.1: R, G, B, C, Y, M; magenta = pheromone).
enum class BlobColour { kRed, kGreen, kBlue, kCyan, kYellow, kMagenta };

struct Rm41Blob {
  BlobColour colour = BlobColour::kRed;
  /// Bearing in the robot frame, radians, counter-clockwise, 0 straight ahead.
  double angle = 0.0;
  /// Distance, metres.
  double distance = 0.0;
};

struct Rm41Input {
  /// prox_i in [0, 1] and the angles RM 4.1 reports for them (rad).
  std::array<double, 8> proximity{};
  std::array<double, 8> proximity_angle{};
  /// Filtered ground value: 0 black, 0.5 grey, 1 white.
  double ground = 1.0;
  /// The camera's blobs. Modules read them through seen_blobs(): with a pending source (the
  /// physics profile's camera) they are fetched on first use, so a control step that reads
  /// none renders and perceives no image (lazy perception).
  mutable std::vector<Rm41Blob> blobs;
  struct BlobSource {
    // Fills `out` with robot `robot`'s blobs; throws std::logic_error if the simulation has
    // stepped since the read that set the source (the blobs would be of another step).
    void (*fetch)(void* context, int robot, double read_time, std::vector<Rm41Blob>& out) = nullptr;
    void* context = nullptr;
    int robot = 0;
    double read_time = 0.0;  // simulated time of the read
  };
  mutable BlobSource pending;  // fetch != nullptr: `blobs` not fetched yet

  const std::vector<Rm41Blob>& seen_blobs() const {
    if (pending.fetch != nullptr) {
      const BlobSource source = pending;
      pending.fetch = nullptr;
      source.fetch(source.context, source.robot, source.read_time, blobs);
    }
    return blobs;
  }

  /// What a module asks of the blobs: those of one colour in its window (blob_in_window), or
  /// with `first` only whether there is one.
  struct BlobQuery {
    BlobColour colour = BlobColour::kMagenta;
    bool front_only = false;
    bool first = false;
  };
  /// A source that answers a query itself (the abstract profile, whose blobs are made one by
  /// one): it gives at least every blob of the colour in the window, in seen_blobs()'s order
  /// (others of the colour may be left out, and with `first` every blob after the first in the
  /// window), so a module's result is what it is from seen_blobs(), without making the blobs
  /// it does not look at.
  struct QuerySource {
    void (*fetch)(void* context, int robot, double read_time, const BlobQuery& query,
                  std::vector<Rm41Blob>& out) = nullptr;
    void* context = nullptr;
    int robot = 0;
    double read_time = 0.0;
  };
  mutable QuerySource query_source;  // fetch == nullptr: blobs_for() gives seen_blobs()
  mutable std::vector<Rm41Blob> queried;

  /// The blobs a module asking `query` needs (it still filters them by colour and window).
  const std::vector<Rm41Blob>& blobs_for(const BlobQuery& query) const {
    if (query_source.fetch == nullptr) return seen_blobs();
    query_source.fetch(query_source.context, query_source.robot, query_source.read_time, query,
                       queried);
    return queried;
  }
};

struct Rm41Output {
  /// Wheel speeds, m/s, in [-0.12, 0.12].
  double left = 0.0, right = 0.0;
  /// UV LEDs lit: 0, 3 (thin trail) or 9 (thick trail).
  int uv_leds = 0;
};

/// RM 4.1 limits used by the modules.
inline constexpr double kMaxWheelSpeed = 0.12;     ///< m/s
inline constexpr double kBlobMinDistance = 0.045;  ///< m: closer blobs are ignored
inline constexpr double kBlobMaxDistance = 0.30;   ///< m: farther blobs are ignored
inline constexpr double kFrontFov = 0.26;          ///< rad: half-width of the "front" window

/// Whether a blob is in a module's window: kBlobMinDistance..kBlobMaxDistance away and, with
/// `front_only`, within kFrontFov of straight ahead.
inline bool blob_in_window(const Rm41Blob& b, bool front_only) {
  if (b.distance < kBlobMinDistance || b.distance > kBlobMaxDistance) return false;
  return !front_only || (b.angle <= kFrontFov && b.angle >= -kFrontFov);
}

/// The angles RM 4.1 reports for the 8 proximity sensors (docs/original.md §1).
std::array<double, 8> rm41_proximity_angles();

/// RM 4.1's ground filter: the last `window` readings of the 3 ground sensors; black (0) if
/// more than `majority` of the 3 x window values are below `black`, white (1) if more than
/// `majority` are above `white`, grey (0.5) otherwise. The history starts white (RM 4.1 pads it
/// so).
class GroundFilter {
 public:
  explicit GroundFilter(int window = 5)
      : window_(window), history_(static_cast<std::size_t>(3 * window), 1.0) {}
  /// Adds one reading of each sensor and returns the filtered value.
  double add(const std::array<double, 3>& readings, int majority, double black, double white) {
    for (int j = 0; j < 3; ++j) {
      history_[static_cast<std::size_t>(j * window_ + head_)] =
          readings[static_cast<std::size_t>(j)];
    }
    head_ = (head_ + 1) % window_;
    int below = 0, above = 0;
    for (double v : history_) {
      if (v < black) ++below;
      if (v > white) ++above;
    }
    return below > majority ? 0.0 : above > majority ? 1.0 : 0.5;
  }

 private:
  int window_;
  int head_ = 0;
  std::vector<double> history_;  // 3 sensors x window, sensor-major ring buffers
};

}  // namespace habanero::epuck

namespace habanero::automode {
// The control software names the interface as its own.
using epuck::BlobColour;
using epuck::kBlobMaxDistance;
using epuck::kBlobMinDistance;
using epuck::kFrontFov;
using epuck::kMaxWheelSpeed;
using epuck::rm41_proximity_angles;
using epuck::Rm41Blob;
using epuck::Rm41Input;
using epuck::Rm41Output;
}  // namespace habanero::automode
