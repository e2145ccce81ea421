#pragma once
// What the omnidirectional camera can see, described without ODE, world/ or robots/: upright
// boxes (wall blocks, obstacles) that may carry lit LEDs, upright cylinders (robots), and a floor
// whose reflectance the caller supplies (grey patches plus the photochromic coating's magenta).
// world/ fills a CameraScene from its arena and the robots' poses once per control step.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <span>

#include "core/pose.h"
#include "optics/camera_model.h"

namespace habanero::optics {

/// Linear RGB, each channel in [0, 1]: a reflectance for surfaces, an emission relative to a
/// white surface's radiance for LEDs.
struct Rgb {
  float r = 0.0f;
  float g = 0.0f;
  float b = 0.0f;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// Nominal emission of an RGB LED showing `colour`: full primaries and pairs of them.
Rgb led_emission(BlobColour colour);

/// An upright box: wall block, lit block or obstacle.
///
/// Lit LEDs are drawn as a horizontal band of height `led_band_height` centred at `led_height`:
/// around the whole block (led_count = 0, the default: a wall block's inward face carries its
/// LEDs behind a diffuser, and from inside the arena only that face is visible), or as
/// `led_count` patches of width `led_width` spaced evenly along the block's longer horizontal
/// side, on both long faces (ARGoS's 2 LEDs per block). Patches narrower than a bearing row of
/// the image may fall between rows: the renderer samples one ray per row.
struct SceneBox {
  /// Centre, metres (z is the centre's height above the floor), and yaw about z, radians.
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;
  /// Full sizes along the box's own axes, metres.
  double size_x = 0.0;
  double size_y = 0.0;
  double size_z = 0.0;
  /// Reflectance of the block's surfaces (guess: light grey painted wood).
  Rgb body{0.6f, 0.6f, 0.6f};
  /// True if the LEDs are lit, with emission `led`.
  bool has_leds = false;
  Rgb led;
  /// Height of the LEDs' centre above the floor, metres (docs/original.md §5: 0.067 m).
  double led_height = 0.067;
  /// Height of the lit band, metres (guess: an LED behind a diffuser looks 1–2 cm tall).
  double led_band_height = 0.02;
  /// 0: band all around; n > 0: n patches along the longer side.
  int led_count = 0;
  /// Width of each patch, metres (led_count > 0).
  double led_width = 0.02;
};

/// An upright cylinder: another robot (it hides what is behind it) or a round obstacle.
/// A cylinder whose footprint contains the viewer is the viewer itself and is never drawn.
struct SceneCylinder {
  /// Axis position, metres.
  double x = 0.0;
  double y = 0.0;
  /// Radius, metres.
  double radius = 0.0;
  /// Heights of the bottom and top faces above the floor, metres.
  double bottom = 0.0;
  double top = 0.0;
  /// Reflectance of the side and top.
  Rgb colour{0.4f, 0.4f, 0.4f};
};

/// What a perception frame (OmniCamera::render_for_blobs) may leave out: a surface whose 8-bit
/// levels cannot enter any colour window of the camera model, whatever the frame's pixel noise.
/// A surface of reflectance R has the noise-free levels L_c = R_c · scale_c (in float, as the
/// renderer computes them: illumination, exposure and this frame's gains in 8-bit levels); the
/// noise moves a level by at most `noise` (the largest magnitude of the noise table, 0 without
/// noise), rounding by half a level more; and BlobDetector's first, widest test keeps a pixel only
/// if its value v (largest channel) is at least `value_floor` and its spread (largest − smallest
/// channel) · 255 is at least `saturation_floor` · v. A pixel no byte values within those bounds
/// can pass is in no window, so it makes no blob whatever its noise.
struct BlobBound {
  std::array<float, 3> scale{};
  float noise = 0.0f;
  int saturation_floor = 0;
  int value_floor = 0;
  /// True if no pixel of reflectance `r` can enter a window (NaN levels: false).
  bool excludes(const Rgb& r) const;
};

/// The floor's reflectance at world points. The renderer asks for every floor pixel of a frame
/// in one call, so an implementation can amortise its look-ups.
class FloorAppearance {
 public:
  virtual ~FloorAppearance() = default;
  /// out[k] = reflectance at points[k] (world frame, metres); out.size() == points.size().
  virtual void reflectance(std::span<const Eigen::Vector2d> points, std::span<Rgb> out) const = 0;
  /// For a perception frame (OmniCamera::render_for_blobs, which calls this only when `bound`
  /// excludes black too): as reflectance(), except that out[k] may be black (0, 0, 0) where
  /// `bound` excludes the reflectance at points[k]. This one is reflectance(); a floor that knows
  /// cheaply where it is plain skips its shading there (MirroredPhotochromicFloor).
  virtual void reflectance_for_blobs(std::span<const Eigen::Vector2d> points, std::span<Rgb> out,
                                     const BlobBound& bound) const;
};

/// A floor given by a function of the point (tests, simple arenas).
class FunctionFloor : public FloorAppearance {
 public:
  explicit FunctionFloor(std::function<Rgb(const Eigen::Vector2d&)> f) : f_(std::move(f)) {}
  void reflectance(std::span<const Eigen::Vector2d> points, std::span<Rgb> out) const override;

 private:
  std::function<Rgb(const Eigen::Vector2d&)> f_;
};

/// Everything in view. Spans refer to the caller's storage for the duration of a render.
struct CameraScene {
  std::span<const SceneBox> boxes;
  std::span<const SceneCylinder> cylinders;
  /// Required.
  const FloorAppearance* floor = nullptr;
};

/// Pose of the viewing robot on the floor: position in metres, yaw in radians. The camera is
/// taken as upright and at its mount height: the e-puck on its skids tilts by about a degree when
/// it accelerates, which moves a floor point seen at 30 cm by about 5 % (1.4 real-image pixels,
/// half a radial column at the default sampling), so pitch and roll are ignored.
using ViewerPose = core::Pose2;

}  // namespace habanero::optics
