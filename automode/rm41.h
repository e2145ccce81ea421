#pragma once
// Reference model RM 4.1 (docs/original.md §1): the only view the control software has of a robot.
// Every fidelity profile fills the same Rm41Input and reads the same Rm41Output, so one
// controller runs in any of them (and, in principle, on the robot).
#include <array>
#include <vector>

namespace habanero::automode {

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
    void (*fetch)(void* context, int robot, double read_time, std::vector<Rm41Blob>& out) =
        nullptr;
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
};

struct Rm41Output {
  /// Wheel speeds, m/s, in [-0.12, 0.12].
  double left = 0.0, right = 0.0;
  /// UV LEDs lit: 0, 3 (thin trail) or 9 (thick trail).
  int uv_leds = 0;
};

/// RM 4.1 limits used by the modules.
inline constexpr double kMaxWheelSpeed = 0.12;    ///< m/s
inline constexpr double kBlobMinDistance = 0.045;  ///< m: closer blobs are ignored
inline constexpr double kBlobMaxDistance = 0.30;   ///< m: farther blobs are ignored
inline constexpr double kFrontFov = 0.26;          ///< rad: half-width of the "front" window

/// The angles RM 4.1 reports for the 8 proximity sensors (docs/original.md §1).
std::array<double, 8> rm41_proximity_angles();

}  // namespace habanero::automode
