#pragma once
// The e-puck's omnidirectional camera as a model (models/optics/camera.xml, docs/sources.md §5).
//
// Projection. The real robot's camera looks up at a convex mirror; its 352 × 288 image shows
// the mirror as a disc of radius 140 px, and the robot's software turns the pixel radius ρ of
// a blob into a floor distance with the fit d_cm = α β^ρ (α = 1.25455, β = 1.03848). This model
// takes that fit as the mirror's profile: the pixel at radius ρ and image bearing φ sees, from
// the optical centre at height h above the floor, along the ray that meets the floor at distance
// d(ρ) = α β^ρ in bearing φ, i.e. a ray θ(ρ) = atan(d(ρ)/h) from the nadir. Every ray points
// below the horizon (d(140 px) = 2.48 m, θ = 87°): the camera sees the floor and, where a wall
// or a robot stands before the floor point, that object. Pixels with d(ρ) below
// `self_mask_distance` (4.5 cm, ρ ≈ 34 px, θ ≈ 20° from the nadir: 90° − 20° = 70°, the ARGoS
// model's aperture) show the robot's own turret and body: they are not part of the image.
//
// Image layout. Rendered images are polar: row j is the bearing φ_j = j · 2π / bearings
// (robot frame, counter-clockwise, row 0 = straight ahead), column i the pixel radius
// ρ_i = inner + (i + ½)(outer − inner) / radial_bins in *real-image* pixels, from the self mask
// (inner) to `outer_radius`. Why polar: a bearing column is one vertical half-plane of the
// world, so occluders are found once per column by an exact 2-D ray cast (walls and robots
// are upright), and uniform steps in ρ are uniform steps in ln d (3.8 % of the distance per real
// pixel), the resolution the mirror itself has. A real mirror image is resampled into this
// layout (camera_mirror.h) and perception then runs unchanged; a rendered polar image can be
// drawn as a mirror image for viewing. Each pixel is one ray through its cell's centre (point
// sampling): features smaller than a cell (6° × 3 px at the shipped sampling, i.e. 3.1 × 3.4 cm
// at 30 cm) can fall between rays; bench/bench_camera measures how often, per sampling.
//
// What it replaces: the ARGoS model ("turret at 0.122 m, 70° aperture") returned blobs with no
// pixels and no noise. Here the same geometry yields an image, and blobs come only from
// perceiving it, with the real robot's distance fit, thresholds and failure modes.
//
// Radiometry. An 8-bit channel value is 255 · exposure · L_c (clamped), with L_c = reflectance_c
// · illumination for lit surfaces and emission_c · led_radiance for lit LEDs; noise (per-frame
// exposure gain, per-channel white balance, per-pixel Gaussian, optional blur) perturbs it.
//
// Perception (perception_blobs.h) converts to HSV on OpenCV's 8-bit scale (hue 0–180),
// thresholds one window per colour, labels connected components and turns each component's
// centroid radius into a distance: the floor fit for the pheromone, corrected for the height of
// what shows the colour (LEDs) — see ColourWindow::height.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "core/model.h"

namespace habanero::optics {

/// The blob colours of RM 4.1; magenta is the pheromone (and a magenta LED).
enum class BlobColour { kRed = 0, kGreen, kBlue, kCyan, kYellow, kMagenta };
inline constexpr int kBlobColours = 6;
/// "red", "green", "blue", "cyan", "yellow", "magenta".
const char* to_string(BlobColour colour);

/// One colour's acceptance window in HSV and its blob limits.
struct ColourWindow {
  /// Hue window on OpenCV's 8-bit scale (degrees / 2, 0–180). hue_min > hue_max means the
  /// window wraps through 0, as red's does.
  int hue_min = 0;
  int hue_max = 180;
  /// Saturation and value windows, 0–255.
  int saturation_min = 0;
  int saturation_max = 255;
  int value_min = 0;
  int value_max = 255;
  /// Accepted blob area, in pixels² of the real 352 × 288 image (so limits do not change with
  /// the rendering resolution).
  double min_area = 0.0;
  double max_area = 1e9;
  /// Height above the floor of what shows this colour, metres: 0 for the pheromone on the
  /// floor, the LED height for lit blocks. A ray through pixel radius ρ passes height z at
  /// horizontal distance d(ρ)(h − z)/h, so the blob distance is the floor fit scaled by that.
  double height = 0.0;
};

/// Geometry of a real camera image, for reading recorded images (camera_mirror.h).
struct MirrorImageGeometry {
  /// Image size, pixels.
  int width = 352;
  int height = 288;
  /// Centre of the mirror disc, pixels (x right, y down, pixel centres at integer coordinates
  /// as in OpenCV).
  double centre_x = 175.5;
  double centre_y = 143.5;
  /// Image angle at which the robot's front appears, radians, counter-clockwise as displayed
  /// (from +x towards −y).
  double forward_angle = 1.5707963267948966;
  /// True if bearings run clockwise in the image (the mirror reverses handedness).
  bool mirrored = false;
};

/// Image noise injection. All zero or `enabled` false: a noise-free, deterministic image.
struct CameraNoise {
  bool enabled = false;
  /// Standard deviation of per-pixel, per-channel Gaussian noise, 8-bit levels.
  double pixel_sigma = 0.0;
  /// Relative standard deviation of the per-frame exposure gain (auto-exposure jitter).
  double gain_sigma = 0.0;
  /// Relative standard deviation of each channel's per-frame gain (white-balance drift).
  double white_balance_sigma = 0.0;
  /// Standard deviation of the optical blur, pixels of the real image; 0 disables it.
  double blur_sigma = 0.0;
};

struct CameraModel {
  /// Name of the camera model (informative).
  std::string name;

  /// Height of the optical centre above the floor, metres.
  double height = 0.122;

  // Projection: floor distance d(ρ) = alpha_cm · beta^ρ centimetres at pixel radius ρ.
  /// α of the fit, centimetres.
  double alpha_cm = 1.25455;
  /// β of the fit, per real-image pixel (> 1).
  double beta = 1.03848;
  /// Radius of the mirror disc in the real image, pixels: the scale the fit is written in.
  double mirror_radius = 140.0;
  /// Floor distance inside which the image shows the robot itself, metres.
  double self_mask_distance = 0.045;

  // Sampling of rendered (polar) images.
  /// Number of bearing rows (one every 2π / bearings radians).
  int bearings = 60;
  /// Number of radial columns between the self mask and outer_radius.
  int radial_bins = 26;
  /// Outer edge of the rendered annulus, real-image pixels (<= mirror_radius).
  double outer_radius = 112.0;

  MirrorImageGeometry mirror_image;

  // Radiometry.
  /// Irradiance of the lit surfaces relative to the one the exposure is set for.
  double illumination = 1.0;
  /// Exposure: 8-bit level = 255 · exposure · radiance.
  double exposure = 1.0;
  /// Radiance of a lit LED's emission colour relative to a white surface under `illumination`.
  double led_radiance = 1.0;

  CameraNoise noise;

  /// 4 or 8: pixel connectivity of blobs.
  int connectivity = 8;
  /// Windows indexed by BlobColour.
  std::array<ColourWindow, kBlobColours> windows{};

  const ColourWindow& window(BlobColour c) const { return windows[static_cast<int>(c)]; }

  // Derived geometry.
  /// Floor distance seen at real-image pixel radius ρ, metres.
  double floor_distance(double radius_px) const;
  /// Real-image pixel radius that sees the floor at distance d (metres, > 0).
  double radius_of(double floor_distance_m) const;
  /// Pixel radius of the self-mask edge, real-image pixels.
  double inner_radius() const { return radius_of(self_mask_distance); }
  /// Width of a radial column, real-image pixels.
  double radial_step() const { return (outer_radius - inner_radius()) / radial_bins; }
  /// Centre radius of column i, real-image pixels.
  double column_radius(int i) const { return inner_radius() + (i + 0.5) * radial_step(); }
  /// Bearing of row j, radians in [0, 2π).
  double row_bearing(int j) const;
  /// Horizontal distance at which the ray through pixel radius ρ reaches height z (metres),
  /// i.e. the distance of a blob of something at height z.
  double distance_at_height(double radius_px, double z) const {
    return floor_distance(radius_px) * (height - z) / height;
  }

  /// Every rule the values break, as "field = value: rule"; empty if the model is usable.
  /// For models built in code; files are checked (with line numbers) by the loader.
  std::vector<std::string> validate() const;
};

/// Reads a <camera> document (models/optics/camera.xml). Every problem is reported with
/// file:line; throws core::ModelError listing them all.
CameraModel load_camera_model(const core::ModelDocument& document);

}  // namespace habanero::optics
