#pragma once
// Floor calibration data (docs/sources.md §6 (a), (b)): the colour of floor spots over time under a
// known UV schedule, read from a spot time-series table or extracted from a video of the floor.
// docs/calibration.md documents the formats with examples.
//
// Every spot is a patch of the same coating; it must start relaxed (white, after a long dark
// rest), because the fit starts each spot from fresh pigment. The irradiance is piecewise
// constant: a table row's irradiance holds from its time until the spot's next row, an
// exposure-log entry's until the spot's next entry.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calibration/csv.h"

namespace habanero::calibration {

inline constexpr int kChannels = 3;  // R, G, B, the material's appearance channels

/// What a colour column measures (docs/sources.md §3, appearance).
enum class FloorObservable {
  kSrgb8,        ///< 8-bit camera value, sRGB-encoded (cameras, videos, images): r, g, b
  kLinear8,      ///< 8-bit camera value linear in reflectance (raw, gamma off): r_linear, ...
  kReflectance,  ///< reflectance in [0, 1] (photodiode, spectrometer): r_reflectance, ...
  kDensity,      ///< reflection optical density of the coloured coating against the unexposed
                 ///< floor, −log10(R / R_white) = 2 D_c x (double pass): r_density, ...
};
/// Unit of an observable's values, for reports ("sRGB counts", "reflectance", ...).
std::string_view observable_unit(FloorObservable observable);

/// One observation of a spot.
struct FloorSample {
  double time = 0.0;                       ///< s
  std::array<double, kChannels> value{};   ///< in the observable's unit
  std::array<bool, kChannels> observed{};  ///< false: no value (empty cell, saturated pixel)
  int line = 0;                            ///< line of the table, or frame number of a video
};

/// Irradiance `irradiance` (W/m^2, >= 0) from `start` (s) until the next step; dark before the
/// first.
struct IrradianceStep {
  double start = 0.0;
  double irradiance = 0.0;
};

struct FloorSpot {
  std::string name;
  std::vector<FloorSample> samples;      ///< strictly increasing time
  std::vector<IrradianceStep> schedule;  ///< strictly increasing start
  /// Irradiance at time t, W/m^2 (the step in force at t).
  double irradiance_at(double t) const;
  /// Time the spot's history starts (its first sample or step), s.
  double start_time() const;
};

struct FloorData {
  std::string description;           ///< what was read, for reports
  std::vector<std::string> sources;  ///< each input file with its FNV-1a hash
  std::uint64_t hash = 0;            ///< FNV-1a 64 over every input's bytes, in order
  FloorObservable observable = FloorObservable::kSrgb8;
  std::array<bool, kChannels> channels{};  ///< channels the data holds
  std::vector<FloorSpot> spots;
  std::size_t saturated = 0;  ///< 8-bit values at 0 or 255 dropped as clipped
  /// Number of (sample, channel) values.
  std::size_t observation_count() const;
};

/// One UV LED of the module, for converting "pwm" + "distance" columns to irradiance with the
/// point-source law (docs/sources.md §4): E = (pwm/255) (m+1) P h^(m+1) / (2π (ρ² + h²)^((m+3)/2)).
struct PointSourceLed {
  double power = 0.0;       ///< radiant power at full PWM (255), W
  double half_angle = 0.0;  ///< half-intensity half-angle θ½, rad
  double height = 0.0;      ///< emitter height above the floor, m
  std::string origin;       ///< "file:line" of the LED
  /// Irradiance (W/m^2) at horizontal distance `distance` (m) from the LED's foot point with
  /// the driver at duty `pwm` (0..255).
  double irradiance(double pwm, double distance) const;
};
/// LED `led_id` of a UV module file (models/optics/uv-ring.xml); it must point straight down,
/// since a distance alone does not place a point in a tilted beam. Throws core::ModelError.
PointSourceLed load_point_source_led(const std::filesystem::path& uv_module_file, int led_id);

/// A spot time-series table. `led` is needed only if the table gives pwm and distance instead
/// of irradiance. Throws core::ModelError listing every problem with file:line.
FloorData parse_floor_table(const CsvTable& table, const PointSourceLed* led);
FloorData load_floor_table(const std::filesystem::path& path, const PointSourceLed* led);

/// A rectangle of the video image averaged as one spot, pixels.
struct SpotRegion {
  std::string spot;
  int x = 0;  ///< left column
  int y = 0;  ///< top row
  int width = 0;
  int height = 0;
  int line = 0;  ///< line of the regions file
};
std::vector<SpotRegion> parse_regions(const CsvTable& table);

struct VideoOptions {
  /// Frames per second; 0: the rate recorded in the video file.
  double fps = 0.0;
  /// Time of the first frame on the exposure log's clock, s.
  double start_time = 0.0;
  /// Frames are linear in reflectance (gamma off) rather than sRGB-encoded.
  bool linear = false;
};

/// The exposure log of a video: which spot got which irradiance when (time, spot, irradiance
/// or pwm + distance). Spots must be among `regions`.
std::vector<std::pair<std::string, std::vector<IrradianceStep>>> parse_exposure_log(
    const CsvTable& table, const std::vector<SpotRegion>& regions, const PointSourceLed* led);

/// Region means of every frame of `video` (any format OpenCV reads) as spot samples, with the
/// schedule of the exposure log. Throws core::UsageError if the video cannot be opened,
/// core::ModelError for bad regions or logs.
FloorData load_floor_video(const std::filesystem::path& video,
                           const std::filesystem::path& regions_file,
                           const std::filesystem::path& exposure_log, const VideoOptions& options,
                           const PointSourceLed* led);

/// True if a table with this header gives pwm and distance (needs a PointSourceLed).
bool table_needs_led(const CsvTable& table);

}  // namespace habanero::calibration
