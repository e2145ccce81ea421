#include "core/format.h"
#include "optics/camera_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace habanero::optics {

namespace {

// Admissible ranges, shared by the file loader and validate() so the two cannot disagree.
core::Range beta_range() { return {1.0, std::numeric_limits<double>::infinity(), true, false}; }
core::Range relative_sigma_range() { return core::Range::between(0.0, 1.0); }
constexpr int kMinBearings = 8;  // below this a bearing row spans > 45°: no bearing to speak of
constexpr int kMaxBins = 4096;
constexpr int kHueMax = 180;  // OpenCV 8-bit hue is degrees / 2
constexpr int kLevelMax = 255;

const char* const kColourNames[kBlobColours] = {"red",  "green",  "blue",
                                                "cyan", "yellow", "magenta"};

}  // namespace

const char* to_string(BlobColour colour) { return kColourNames[static_cast<int>(colour)]; }

double CameraModel::floor_distance(double radius_px) const {
  // The fit is written for the real image's pixels; alpha is in centimetres.
  return 0.01 * alpha_cm * std::pow(beta, radius_px);
}

double CameraModel::radius_of(double floor_distance_m) const {
  return std::log(100.0 * floor_distance_m / alpha_cm) / std::log(beta);
}

double CameraModel::row_bearing(int j) const { return 2.0 * std::numbers::pi * j / bearings; }

std::vector<std::string> CameraModel::validate() const {
  std::vector<std::string> problems;
  auto check = [&](const std::string& field, double value, const core::Range& range) {
    if (!range.contains(value))
      problems.push_back(field + " = " + core::format_number(value) + ": " + range.describe());
  };
  check("height", height, core::Range::positive());
  check("alpha_cm", alpha_cm, core::Range::positive());
  check("beta", beta, beta_range());
  check("mirror_radius", mirror_radius, core::Range::positive());
  check("self_mask_distance", self_mask_distance, core::Range::positive());
  check("bearings", bearings, core::Range::between(kMinBearings, kMaxBins));
  check("radial_bins", radial_bins, core::Range::between(1, kMaxBins));
  check("outer_radius", outer_radius, {0.0, mirror_radius, true, false});
  if (problems.empty()) {
    // Only meaningful once the projection itself is sound.
    check("self_mask_distance", self_mask_distance,
          {0.01 * alpha_cm, floor_distance(outer_radius), false, true});
  }
  check("mirror_image.width", mirror_image.width, core::Range::between(1, 100000));
  check("mirror_image.height", mirror_image.height, core::Range::between(1, 100000));
  check("mirror_image.centre_x", mirror_image.centre_x, core::Range::any());
  check("mirror_image.centre_y", mirror_image.centre_y, core::Range::any());
  check("mirror_image.forward_angle", mirror_image.forward_angle, core::Range::any());
  check("illumination", illumination, core::Range::positive());
  check("exposure", exposure, core::Range::positive());
  check("led_radiance", led_radiance, core::Range::positive());
  check("noise.pixel_sigma", noise.pixel_sigma, core::Range::between(0.0, kLevelMax));
  check("noise.gain_sigma", noise.gain_sigma, relative_sigma_range());
  check("noise.white_balance_sigma", noise.white_balance_sigma, relative_sigma_range());
  check("noise.blur_sigma", noise.blur_sigma, core::Range::between(0.0, mirror_radius));
  if (connectivity != 4 && connectivity != 8) {
    problems.push_back("connectivity = " + std::to_string(connectivity) + ": must be 4 or 8");
  }
  for (int c = 0; c < kBlobColours; ++c) {
    const ColourWindow& w = windows[c];
    const std::string p = std::string("windows.") + kColourNames[c] + ".";
    check(p + "hue_min", w.hue_min, core::Range::between(0, kHueMax));
    check(p + "hue_max", w.hue_max, core::Range::between(0, kHueMax));
    check(p + "saturation_min", w.saturation_min, core::Range::between(0, w.saturation_max));
    check(p + "saturation_max", w.saturation_max, core::Range::between(0, kLevelMax));
    check(p + "value_min", w.value_min, core::Range::between(0, w.value_max));
    check(p + "value_max", w.value_max, core::Range::between(0, kLevelMax));
    check(p + "min_area", w.min_area, core::Range::non_negative());
    check(p + "max_area", w.max_area, core::Range::at_least(w.min_area));
    check(p + "height", w.height, {0.0, height, false, true});
  }
  return problems;
}

CameraModel load_camera_model(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("camera");
  CameraModel m;
  m.name = root.text("name", "");

  // Physical ranges (docs/models.md): a turret on a small robot, a mirror imaged by a small
  // sensor (the e-puck's is 352 x 288 px).
  m.height = root.child("mount").number("height", Range{0.0, 1.0, true, false}.usual(0.05, 0.3));

  auto projection = root.child("projection");
  m.alpha_cm = projection.number("alpha_cm", Range{0.0, 1000.0, true, false}.usual(0.1, 10));
  m.beta = projection.number("beta", beta_range());
  m.mirror_radius = projection.number("mirror_radius", Range{0.0, 1e4, true, false}.usual(20, 1000));
  m.self_mask_distance =
      projection.number("self_mask_distance", Range{0.0, 1.0, true, false}.usual(0.02, 0.1));
  const bool projection_ok = projection.valid() && m.alpha_cm > 0.0 && m.beta > 1.0 &&
                             m.mirror_radius > 0.0 && m.self_mask_distance > 0.0;
  if (projection_ok && m.self_mask_distance < 0.01 * m.alpha_cm) {
    projection.attribute_error("self_mask_distance",
                               "must be >= alpha_cm / 100 (" + core::format_number(0.01 * m.alpha_cm) +
                                   " m, the floor distance at the image centre)");
  }

  auto sampling = root.child("sampling");
  m.bearings = sampling.integer("bearings", kMinBearings, kMaxBins);
  m.radial_bins = sampling.integer("radial_bins", 1, kMaxBins);
  m.outer_radius = sampling.number("outer_radius", Range::positive());
  if (projection_ok && sampling.valid() && sampling.has("outer_radius") && m.outer_radius > 0.0) {
    if (m.outer_radius > m.mirror_radius) {
      sampling.attribute_error("outer_radius",
                               "must be <= the mirror radius (" + core::format_number(m.mirror_radius) + " px)");
    } else if (m.outer_radius <= m.inner_radius()) {
      sampling.attribute_error(
          "outer_radius", "must be > the self mask's radius (" + core::format_number(m.inner_radius()) + " px)");
    }
  }

  auto mirror = root.child("mirror_image");
  m.mirror_image.width = mirror.integer("width", 1, 100000);
  m.mirror_image.height = mirror.integer("height", 1, 100000);
  // The mirror's centre lies on the image (a pixel coordinate); the forward direction is an
  // angle in radians.
  m.mirror_image.centre_x =
      mirror.number("centre_x", Range::between(0, std::max(1, m.mirror_image.width)));
  m.mirror_image.centre_y =
      mirror.number("centre_y", Range::between(0, std::max(1, m.mirror_image.height)));
  m.mirror_image.forward_angle = mirror.number("forward_angle", Range::between(-7, 7));
  m.mirror_image.mirrored = mirror.flag("mirrored", false);

  auto radiometry = root.child("radiometry");
  // Relative to the shipped calibration (1): a thousandfold is another camera.
  const Range relative = Range{0.0, 1000.0, true, false}.usual(0.1, 10);
  m.illumination = radiometry.number("illumination", relative);
  m.exposure = radiometry.number("exposure", relative);
  m.led_radiance = radiometry.number("led_radiance", relative);

  // Optional: absent means a noise-free camera. Present means enabled unless enabled="false",
  // which lets a file document levels without using them.
  if (auto noise = root.optional_child("noise")) {
    m.noise.enabled = noise->flag("enabled", true);
    m.noise.pixel_sigma = noise->number("pixel_sigma", Range::between(0.0, kLevelMax));
    m.noise.gain_sigma = noise->number("gain_sigma", relative_sigma_range());
    m.noise.white_balance_sigma = noise->number("white_balance_sigma", relative_sigma_range());
    m.noise.blur_sigma = noise->number("blur_sigma", Range::between(0.0, m.mirror_radius));
  }

  auto blobs = root.child("blobs");
  m.connectivity = blobs.integer("connectivity", 8, 4, 8);
  if (blobs.valid() && m.connectivity != 4 && m.connectivity != 8) {
    blobs.attribute_error("connectivity", "must be 4 or 8");
  }
  std::array<int, kBlobColours> first_line{};  // 0: not seen yet
  for (const auto& colour : blobs.children("colour")) {
    const std::string name =
        colour.choice("name", {"red", "green", "blue", "cyan", "yellow", "magenta"});
    // choice() falls back to "red" on a bad name; such an element is reported already and must
    // not also count as a second red, but its attributes are still checked.
    int c = -1;
    if (colour.has("name") && colour.text("name") == name) {
      c = 0;
      while (c < kBlobColours - 1 && name != kColourNames[c]) ++c;
      if (first_line[c] != 0) {
        colour.error("<colour name=\"" + name + "\"> appears twice (first at line " +
                     std::to_string(first_line[c]) + ")");
      } else {
        first_line[c] = colour.line();
      }
    }
    ColourWindow unused;
    ColourWindow& w = c >= 0 ? m.windows[c] : unused;
    w.hue_min = colour.integer("hue_min", 0, kHueMax);
    w.hue_max = colour.integer("hue_max", 0, kHueMax);
    w.saturation_min = colour.integer("saturation_min", 0, kLevelMax);
    w.saturation_max = colour.integer("saturation_max", 0, kLevelMax);
    w.value_min = colour.integer("value_min", 0, kLevelMax);
    w.value_max = colour.integer("value_max", 0, kLevelMax);
    if (colour.has("saturation_max") && w.saturation_min > w.saturation_max) {
      colour.attribute_error(
          "saturation_min", "must be <= saturation_max (" + std::to_string(w.saturation_max) + ")");
    }
    if (colour.has("value_max") && w.value_min > w.value_max) {
      colour.attribute_error("value_min",
                             "must be <= value_max (" + std::to_string(w.value_max) + ")");
    }
    w.min_area = colour.number("min_area", Range::between(0, 1e8));
    w.max_area = colour.number("max_area", Range::between(0, 1e8));
    if (colour.has("min_area") && colour.has("max_area") && w.max_area < w.min_area) {
      colour.attribute_error("max_area", "must be >= min_area (" + core::format_number(w.min_area) + ")");
    }
    w.height = colour.number("height", Range::non_negative());
    if (m.height > 0.0 && w.height >= m.height) {
      colour.attribute_error("height", "must be < the camera height (" + core::format_number(m.height) +
                                           " m): the camera cannot see it from above");
    }
  }
  if (blobs.valid()) {
    for (int c = 0; c < kBlobColours; ++c) {
      if (first_line[c] == 0) {
        blobs.error(std::string("<blobs> is missing <colour name=\"") + kColourNames[c] + "\">");
      }
    }
  }
  reader.finish();
  return m;
}

}  // namespace habanero::optics
