// Tests of the omnidirectional camera: blobs of the pheromone and of lit blocks found at the
// bearing and distance where the scene puts them, occlusion by robots, the robot's own body never
// seen, noise determinism and levels, the real-image path (mirror image → polar → blobs), the
// photochromic floor adapter, and the camera model loader's error messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "core/model.h"
#include "core/random.h"
#include "core/simd.h"
#include "optics/camera_floor.h"
#include "optics/camera_mirror.h"
#include "optics/camera_model.h"
#include "optics/camera_render.h"
#include "optics/camera_scene.h"
#include "optics/perception_blobs.h"
#include "photochromic/field.h"
#include "photochromic/material.h"

namespace habanero::optics {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180.0;

const std::filesystem::path kModels = HABANERO_MODELS_DIR;

CameraModel shipped_model() {
  return load_camera_model(core::ModelDocument::load_file(kModels / "optics/camera.xml"));
}

// The shipped model without noise: tests of geometry must not depend on random draws.
CameraModel clean_model() {
  CameraModel m = shipped_model();
  m.noise.enabled = false;
  return m;
}

// White coating (models/floor/phormica.xml: 0.85) and the coating at x = 0.9 (its
// Beer–Lambert colour with densities r 0.08, g 0.5, b 0.12).
const Rgb kWhite{0.85f, 0.85f, 0.85f};
Rgb magenta_coating() {
  const double x = 0.9;
  auto channel = [&](double density) {
    return static_cast<float>(0.85 * std::pow(10.0, -2.0 * density * x));
  };
  return {channel(0.08), channel(0.5), channel(0.12)};
}

struct Disc {
  Eigen::Vector2d centre;
  double radius;  // metres
};

// A white floor with magenta discs.
FunctionFloor spotted_floor(std::vector<Disc> discs) {
  const Rgb magenta = magenta_coating();
  return FunctionFloor([discs, magenta](const Eigen::Vector2d& p) {
    for (const Disc& d : discs) {
      if ((p - d.centre).norm() <= d.radius) return magenta;
    }
    return kWhite;
  });
}

// The viewer used by most tests: off the origin and turned, so that robot-frame bearings are
// not world bearings.
const ViewerPose kViewer{0.1, -0.2, 0.7};

// World point at robot-frame bearing `bearing` (rad) and distance `distance` (m) from kViewer.
Eigen::Vector2d at(double bearing, double distance) {
  return {kViewer.x + distance * std::cos(kViewer.yaw + bearing),
          kViewer.y + distance * std::sin(kViewer.yaw + bearing)};
}

// A small lit block (3 × 3 × 10 cm) centred at bearing/distance, one face turned to the viewer.
SceneBox lit_block(double bearing, double distance, BlobColour colour) {
  SceneBox box;
  const Eigen::Vector2d c = at(bearing, distance);
  box.x = c.x();
  box.y = c.y();
  box.z = 0.05;
  box.yaw = kViewer.yaw + bearing;
  box.size_x = 0.03;
  box.size_y = 0.03;
  box.size_z = 0.1;
  box.has_leds = true;
  box.led = led_emission(colour);
  return box;
}

// Another e-puck: body radius 0.035 m (docs/sources.md §1), turret top above the camera (guess).
SceneCylinder robot_at(const Eigen::Vector2d& p) {
  SceneCylinder c;
  c.x = p.x();
  c.y = p.y();
  c.radius = 0.035;
  c.bottom = 0.0;
  c.top = 0.13;
  return c;
}

double angle_error(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

std::vector<Blob> look(OmniCamera& camera, const CameraScene& scene,
                       const ViewerPose& pose = kViewer) {
  cv::Mat image;
  camera.render(scene, pose, image);
  return perceive(image, camera.model());
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// Switches the AVX2 paths back on when a test that compares both ends, an early return of a
// failed assertion included, so later tests run as shipped.
struct Avx2Restore {
  ~Avx2Restore() { core::simd::allow_avx2(true); }
};

// The same frame's float levels on the AVX2 and the portable paths.
bool same_levels_on_both_paths(OmniCamera& camera, const CameraScene& scene, const ViewerPose& pose,
                               std::uint64_t seed) {
  cv::Mat wide, portable;
  core::simd::allow_avx2(true);
  camera.render(scene, pose, wide, seed);
  const cv::Mat wide_levels = camera.last_levels().clone();
  core::simd::allow_avx2(false);
  camera.render(scene, pose, portable, seed);
  core::simd::allow_avx2(true);
  const cv::Mat& levels = camera.last_levels();
  const std::size_t bytes = levels.total() * levels.elemSize();
  return identical(wide, portable) && wide_levels.total() * wide_levels.elemSize() == bytes &&
         std::memcmp(wide_levels.data, levels.data, bytes) == 0;
}

std::string describe(const std::vector<Blob>& blobs) {
  std::string s;
  for (const Blob& b : blobs) {
    s += std::string(to_string(b.colour)) + " at " + std::to_string(b.angle / kDegree) + " deg, " +
         std::to_string(b.distance) + " m, " + std::to_string(b.area) + " px2; ";
  }
  return s.empty() ? "no blobs" : s;
}

// ---------------------------------------------------------------------------------------------
// Projection

TEST(CameraModel, ShippedFileLoadsAndIsValid) {
  const CameraModel m = shipped_model();
  EXPECT_EQ(m.name, "epuck-omnidirectional");
  EXPECT_DOUBLE_EQ(m.height, 0.122);
  EXPECT_DOUBLE_EQ(m.alpha_cm, 1.25455);
  EXPECT_DOUBLE_EQ(m.beta, 1.03848);
  EXPECT_DOUBLE_EQ(m.window(BlobColour::kMagenta).height, 0.0);
  EXPECT_DOUBLE_EQ(m.window(BlobColour::kGreen).height, 0.067);
  EXPECT_TRUE(m.noise.enabled);
  EXPECT_TRUE(m.validate().empty());
}

TEST(CameraModel, ProjectionIsThePublishedFit) {
  const CameraModel m = shipped_model();
  // d_cm = 1.25455 · 1.03848^ρ at a few radii, computed by hand.
  EXPECT_NEAR(m.floor_distance(0.0), 0.0125455, 1e-9);
  EXPECT_NEAR(m.floor_distance(100.0), 0.0125455 * std::pow(1.03848, 100.0), 1e-12);
  EXPECT_NEAR(m.radius_of(m.floor_distance(84.07)), 84.07, 1e-9);
  // The self mask edge: 4.5 cm at 33.83 px, 20.2° from the nadir (70° "aperture").
  EXPECT_NEAR(m.inner_radius(), 33.83, 0.01);
  EXPECT_NEAR(std::atan(0.045 / m.height) / kDegree, 20.25, 0.01);
  // An LED at 0.067 m seen at the radius whose floor distance is d is at d (0.122−0.067)/0.122.
  EXPECT_NEAR(m.distance_at_height(m.radius_of(0.5), 0.067), 0.5 * 0.055 / 0.122, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Blobs where the scene puts them

struct Target {
  double bearing;   // rad, robot frame
  double distance;  // m
};

class MagentaSpot : public ::testing::TestWithParam<Target> {};

// Spots as wide as the thin trail (4 cm: the original's cells within 2 cm of the robot,
// docs/original.md §6). Smaller features can fall between the image's samples (bench_camera).
constexpr double kSpotRadius = 0.02;

TEST_P(MagentaSpot, DetectedAtItsBearingAndDistance) {
  const Target t = GetParam();
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({{at(t.bearing, t.distance), kSpotRadius}});
  const auto blobs = look(camera, CameraScene{{}, {}, &floor});
  ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
  EXPECT_EQ(blobs[0].colour, BlobColour::kMagenta);
  EXPECT_LE(angle_error(blobs[0].angle, t.bearing), 5.0 * kDegree) << describe(blobs);
  EXPECT_NEAR(blobs[0].distance, t.distance, 0.10 * t.distance) << describe(blobs);
}

INSTANTIATE_TEST_SUITE_P(FiveToThirtyCentimetres, MagentaSpot,
                         ::testing::Values(Target{0.0, 0.10}, Target{0.4, 0.06}, Target{-1.2, 0.15},
                                           Target{2.0, 0.20}, Target{3.1, 0.25}, Target{-2.6, 0.30},
                                           Target{1.0, 0.12}, Target{-0.3, 0.28}));

TEST(MagentaSpotAnywhere, NearlyAlwaysDetectedAndAlwaysWhereItIs) {
  // 300 random placements within 5–30 cm, with the default noise: bench_camera measures 99.9 %
  // detection at the shipped sampling; every detection must be within ±5° and ±10 %.
  const CameraModel m = shipped_model();
  OmniCamera camera(m);
  BlobDetector detector(m);
  core::RandomStream rng(21, "test/spots"), noise(21, "test/noise");
  cv::Mat image;
  std::vector<Blob> blobs;
  int detected = 0;
  const int trials = 300;
  for (int k = 0; k < trials; ++k) {
    const double bearing = rng.uniform(-kPi, kPi);
    const double distance = rng.uniform(0.05, 0.30);
    const FunctionFloor floor = spotted_floor({{at(bearing, distance), kSpotRadius}});
    camera.render(CameraScene{{}, {}, &floor}, kViewer, image, noise);
    detector.detect(image, blobs);
    ASSERT_LE(blobs.size(), 1u) << describe(blobs);
    if (blobs.empty()) continue;
    ++detected;
    EXPECT_LE(angle_error(blobs[0].angle, bearing), 5.0 * kDegree) << k << ": " << describe(blobs);
    EXPECT_NEAR(blobs[0].distance, distance, 0.10 * distance) << k << ": " << describe(blobs);
  }
  EXPECT_GE(detected, trials - 3);
}

struct ColouredTarget {
  double bearing;
  double distance;  // of the block's centre, m
  BlobColour colour;
};

class LitBlock : public ::testing::TestWithParam<ColouredTarget> {};

TEST_P(LitBlock, DetectedAtItsBearingAndDistance) {
  const ColouredTarget t = GetParam();
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({});
  const std::vector<SceneBox> boxes = {lit_block(t.bearing, t.distance, t.colour)};
  const auto blobs = look(camera, CameraScene{boxes, {}, &floor});
  ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
  EXPECT_EQ(blobs[0].colour, t.colour) << describe(blobs);
  EXPECT_LE(angle_error(blobs[0].angle, t.bearing), 5.0 * kDegree) << describe(blobs);
  // What the camera sees is the LED on the face turned to it, half a block nearer.
  const double face = t.distance - 0.015;
  EXPECT_NEAR(blobs[0].distance, face, 0.10 * face) << describe(blobs);
}

INSTANTIATE_TEST_SUITE_P(TenToThirtyCentimetres, LitBlock,
                         ::testing::Values(ColouredTarget{0.0, 0.10, BlobColour::kGreen},
                                           ColouredTarget{1.3, 0.15, BlobColour::kBlue},
                                           ColouredTarget{-0.8, 0.20, BlobColour::kRed},
                                           ColouredTarget{2.9, 0.25, BlobColour::kCyan},
                                           ColouredTarget{-2.2, 0.30, BlobColour::kYellow},
                                           ColouredTarget{0.5, 0.22, BlobColour::kGreen}));

TEST(LitBlock, ArenaWallBlockFaceOnIsOneBlobAtItsFace) {
  // An arena block (0.01 × 0.25 × 0.1 m, LEDs at 0.067 m) square to the line of sight: its
  // band spans ±32° at 20 cm; the blob centroid must stay at its foot of perpendicular.
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({});
  for (double distance : {0.2, 0.3}) {
    const double bearing = -1.0;
    SceneBox wall;
    const Eigen::Vector2d c = at(bearing, distance + 0.005);
    wall.x = c.x();
    wall.y = c.y();
    wall.z = 0.05;
    wall.yaw = kViewer.yaw + bearing;  // thin along the line of sight
    wall.size_x = 0.01;
    wall.size_y = 0.25;
    wall.size_z = 0.1;
    wall.has_leds = true;
    wall.led = led_emission(BlobColour::kGreen);
    const std::vector<SceneBox> boxes = {wall};
    const auto blobs = look(camera, CameraScene{boxes, {}, &floor});
    ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
    EXPECT_EQ(blobs[0].colour, BlobColour::kGreen);
    EXPECT_LE(angle_error(blobs[0].angle, bearing), 5.0 * kDegree) << describe(blobs);
    EXPECT_NEAR(blobs[0].distance, distance, 0.10 * distance) << describe(blobs);
  }
}

TEST(LitBlock, UnlitBlockAndGreyRobotAreNoBlobs) {
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({});
  SceneBox dark = lit_block(0.3, 0.15, BlobColour::kGreen);
  dark.has_leds = false;
  const std::vector<SceneBox> boxes = {dark};
  const std::vector<SceneCylinder> robots = {robot_at(at(-1.5, 0.12))};
  EXPECT_TRUE(look(camera, CameraScene{boxes, robots, &floor}).empty());
}

TEST(LitBlock, DiscreteLedsGiveOneBlobEach) {
  // ARGoS-style: two LED patches on a 25 cm block seen face-on at 20 cm, at ±6.25 cm along it.
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({});
  SceneBox wall;
  const Eigen::Vector2d c = at(0.0, 0.205);
  wall.x = c.x();
  wall.y = c.y();
  wall.z = 0.05;
  wall.yaw = kViewer.yaw;
  wall.size_x = 0.01;
  wall.size_y = 0.25;
  wall.size_z = 0.1;
  wall.has_leds = true;
  wall.led = led_emission(BlobColour::kBlue);
  wall.led_count = 2;
  wall.led_width = 0.03;
  const std::vector<SceneBox> boxes = {wall};
  const auto blobs = look(camera, CameraScene{boxes, {}, &floor});
  ASSERT_EQ(blobs.size(), 2u) << describe(blobs);
  const double expected = std::atan2(0.0625, 0.2);
  std::vector<double> angles = {blobs[0].angle, blobs[1].angle};
  std::sort(angles.begin(), angles.end());
  EXPECT_LE(angle_error(angles[0], -expected), 5.0 * kDegree) << describe(blobs);
  EXPECT_LE(angle_error(angles[1], expected), 5.0 * kDegree) << describe(blobs);
}

TEST(Perception, BlobAcrossTheImageSeamIsOneBlob) {
  // Bearing −2.5° lies between the last row (−6°) and the first (0°): a 3 cm spot at 15 cm
  // covers both; without joining the seam it would come out as two blobs.
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({{at(-2.5 * kDegree, 0.15), 0.015}});
  const auto blobs = look(camera, CameraScene{{}, {}, &floor});
  ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
  EXPECT_LE(angle_error(blobs[0].angle, -2.5 * kDegree), 3.0 * kDegree) << describe(blobs);
}

TEST(Perception, SeveralBlobsOfSeveralColours) {
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({{at(1.0, 0.1), 0.015}, {at(-2.0, 0.2), 0.015}});
  const std::vector<SceneBox> boxes = {lit_block(2.5, 0.2, BlobColour::kGreen),
                                       lit_block(-0.5, 0.25, BlobColour::kBlue)};
  const auto blobs = look(camera, CameraScene{boxes, {}, &floor});
  ASSERT_EQ(blobs.size(), 4u) << describe(blobs);
  // Ordered by colour: green, blue, then the two magenta spots.
  EXPECT_EQ(blobs[0].colour, BlobColour::kGreen);
  EXPECT_EQ(blobs[1].colour, BlobColour::kBlue);
  EXPECT_EQ(blobs[2].colour, BlobColour::kMagenta);
  EXPECT_EQ(blobs[3].colour, BlobColour::kMagenta);
}

TEST(Perception, RejectsAnImageOfTheWrongShape) {
  const CameraModel m = clean_model();
  BlobDetector detector(m);
  std::vector<Blob> blobs;
  cv::Mat wrong(m.bearings + 1, m.radial_bins, CV_8UC3, cv::Scalar::all(200));
  EXPECT_THROW(detector.detect(wrong, blobs), std::invalid_argument);
  cv::Mat grey(m.bearings, m.radial_bins, CV_8UC1, cv::Scalar::all(200));
  EXPECT_THROW(detector.detect(grey, blobs), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Occlusion and the viewer's own body

TEST(Occlusion, RobotInBetweenHidesTheBlock) {
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({});
  const double bearing = 0.9;
  const std::vector<SceneBox> boxes = {lit_block(bearing, 0.30, BlobColour::kGreen)};
  ASSERT_EQ(look(camera, CameraScene{boxes, {}, &floor}).size(), 1u);  // visible alone
  const std::vector<SceneCylinder> robots = {robot_at(at(bearing, 0.15))};
  const auto blobs = look(camera, CameraScene{boxes, robots, &floor});
  EXPECT_TRUE(blobs.empty()) << describe(blobs);
}

TEST(Occlusion, RobotHidesThePheromoneBehindItButNotBeforeIt) {
  OmniCamera camera(clean_model());
  const double bearing = -2.0;
  const FunctionFloor floor =
      spotted_floor({{at(bearing, 0.08), 0.012}, {at(bearing, 0.28), 0.015}});
  const std::vector<SceneCylinder> robots = {robot_at(at(bearing, 0.17))};
  const auto blobs = look(camera, CameraScene{{}, robots, &floor});
  ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
  EXPECT_NEAR(blobs[0].distance, 0.08, 0.008) << describe(blobs);
}

TEST(Occlusion, LowObstacleHidesTheFloorJustBehindItOnly) {
  // A 4 cm high box at 10–14 cm: from 12.2 cm up the camera's rays fall behind it onto the floor
  // beyond (shadow: 14 cm · 0.122 / (0.122 − 0.04) = 20.8 cm), so a spot at 26 cm is seen.
  OmniCamera camera(clean_model());
  const double bearing = 0.5;
  SceneBox low;
  const Eigen::Vector2d c = at(bearing, 0.12);
  low.x = c.x();
  low.y = c.y();
  low.z = 0.02;
  low.yaw = kViewer.yaw + bearing;
  low.size_x = 0.04;
  low.size_y = 0.10;
  low.size_z = 0.04;
  const std::vector<SceneBox> boxes = {low};
  const FunctionFloor hidden = spotted_floor({{at(bearing, 0.175), 0.012}});
  EXPECT_TRUE(look(camera, CameraScene{boxes, {}, &hidden}).empty());
  const FunctionFloor seen = spotted_floor({{at(bearing, 0.26), 0.015}});
  const auto blobs = look(camera, CameraScene{boxes, {}, &seen});
  ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
  EXPECT_NEAR(blobs[0].distance, 0.26, 0.026);
}

TEST(SelfImage, EmptySceneHasNoBlobs) {
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({});
  for (double yaw : {0.0, 1.0, -2.5}) {
    const auto blobs = look(camera, CameraScene{{}, {}, &floor}, {0.3, 0.1, yaw});
    EXPECT_TRUE(blobs.empty()) << describe(blobs);
  }
}

TEST(SelfImage, PheromoneUnderTheRobotIsNotSeenButJustOutsideIs) {
  OmniCamera camera(clean_model());
  // Under the robot: a 4 cm disc centred on the viewer (a fresh trail it stands on).
  const FunctionFloor under = spotted_floor({{at(0.0, 0.0), 0.04}});
  const auto none = look(camera, CameraScene{{}, {}, &under});
  EXPECT_TRUE(none.empty()) << describe(none);
  // Just beyond the 4.5 cm mask.
  const FunctionFloor beside = spotted_floor({{at(1.0, 0.06), 0.012}});
  const auto blobs = look(camera, CameraScene{{}, {}, &beside});
  ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
  EXPECT_NEAR(blobs[0].distance, 0.06, 0.006);
}

TEST(SelfImage, OwnBodyInTheSceneIsNeverDrawn) {
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({{at(0.5, 0.2), 0.015}});
  // A few millimetres off the camera axis, as a body pose from the physics may be.
  SceneCylinder self = robot_at({kViewer.x + 0.005, kViewer.y - 0.003});
  self.colour = led_emission(BlobColour::kRed);  // it would be a blob all around if drawn
  const std::vector<SceneCylinder> with_self = {self};
  cv::Mat alone, with;
  camera.render(CameraScene{{}, {}, &floor}, kViewer, alone);
  camera.render(CameraScene{{}, with_self, &floor}, kViewer, with);
  EXPECT_TRUE(identical(alone, with));
}

TEST(SelfImage, TouchingRobotFillsTheViewOnItsSide) {
  // A robot touching the viewer (centres 7 cm apart) hides a spot right behind it.
  OmniCamera camera(clean_model());
  const FunctionFloor floor = spotted_floor({{at(0.0, 0.12), 0.015}});
  const std::vector<SceneCylinder> robots = {robot_at(at(0.0, 0.07))};
  EXPECT_TRUE(look(camera, CameraScene{{}, robots, &floor}).empty());
}

// ---------------------------------------------------------------------------------------------
// Noise

// A scene with floor, a lit block and a robot, for image comparisons.
struct BusyScene {
  FunctionFloor floor = spotted_floor({{at(1.0, 0.15), 0.02}});
  std::vector<SceneBox> boxes = {lit_block(-1.0, 0.2, BlobColour::kGreen)};
  std::vector<SceneCylinder> robots = {robot_at(at(2.5, 0.2))};
  CameraScene scene() const { return CameraScene{boxes, robots, &floor}; }
};

TEST(Noise, OffGivesTheSameImageEveryTime) {
  CameraModel m = shipped_model();
  m.noise.enabled = false;
  OmniCamera camera(m);
  BusyScene s;
  cv::Mat a, b, c;
  camera.render(s.scene(), kViewer, a);
  core::RandomStream stream(7);
  camera.render(s.scene(), kViewer, b, stream);
  camera.render(s.scene(), kViewer, c, std::uint64_t{8});
  EXPECT_TRUE(identical(a, b));
  EXPECT_TRUE(identical(a, c));
  // Disabled noise draws nothing: the stream is where a fresh one is.
  core::RandomStream fresh(7);
  EXPECT_EQ(stream.next_u64(), fresh.next_u64());
}

TEST(Noise, SameSeedSameImageOtherSeedOtherImage) {
  OmniCamera camera(shipped_model());
  BusyScene s;
  cv::Mat clean, a, b, c;
  camera.render(s.scene(), kViewer, clean);
  camera.render(s.scene(), kViewer, a, std::uint64_t{42});
  camera.render(s.scene(), kViewer, b, std::uint64_t{42});
  camera.render(s.scene(), kViewer, c, std::uint64_t{43});
  EXPECT_TRUE(identical(a, b));
  EXPECT_FALSE(identical(a, c));
  EXPECT_FALSE(identical(a, clean));
  // The same holds through a stream: two streams with one seed give equal frame sequences.
  core::RandomStream s1(5, "robot/1/camera"), s2(5, "robot/1/camera");
  cv::Mat f1, f2;
  for (int k = 0; k < 3; ++k) {
    camera.render(s.scene(), kViewer, f1, s1);
    camera.render(s.scene(), kViewer, f2, s2);
    EXPECT_TRUE(identical(f1, f2));
  }
  EXPECT_FALSE(identical(f1, a));
}

TEST(Noise, PixelNoiseHasTheModelsStandardDeviation) {
  CameraModel m = shipped_model();
  m.noise.pixel_sigma = 3.0;
  m.noise.gain_sigma = 0.0;
  m.noise.white_balance_sigma = 0.0;
  OmniCamera camera(m);
  // Reflectance 0.8: level 204.0 exactly (no rounding bias in the clean image), far from clipping.
  const FunctionFloor floor([](const Eigen::Vector2d&) { return Rgb{0.8f, 0.8f, 0.8f}; });
  cv::Mat clean, noisy;
  camera.render(CameraScene{{}, {}, &floor}, kViewer, clean);
  ASSERT_EQ(clean.at<cv::Vec3b>(0, 0), cv::Vec3b(204, 204, 204));
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    camera.render(CameraScene{{}, {}, &floor}, kViewer, noisy, seed);
    cv::Mat diff;
    noisy.convertTo(diff, CV_64FC3);
    cv::Mat base;
    clean.convertTo(base, CV_64FC3);
    diff -= base;
    const cv::Scalar s = cv::sum(diff);
    const cv::Scalar s2 = cv::sum(diff.mul(diff));
    sum += s[0] + s[1] + s[2];
    sum2 += s2[0] + s2[1] + s2[2];
    n += diff.rows * diff.cols * 3;
  }
  const double mean = sum / n;
  // Rounding to levels adds 1/12 level² of variance.
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(sd, std::sqrt(9.0 + 1.0 / 12.0), 0.1);
}

// The AVX2 path adds the noise and converts to 8 bits 40 levels at a time and leaves the rest
// to the portable loops: samplings whose level count is and is not a multiple of 40, strong
// noise so that levels clip at 0 and 255 (a lit LED, a black robot), with and without blur.
TEST(Noise, PixelNoiseIsTheSameOnBothPathsAtAnySampling) {
  Avx2Restore restore;
  if (!core::simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the portable path runs";
  BusyScene s;
  const int samplings[][2] = {{60, 26}, {9, 5}, {13, 3}, {36, 11}, {8, 1}};
  int zeros = 0, full = 0;  // clipped levels, over all samplings
  for (const auto& sampling : samplings) {
    for (const double blur : {0.0, 1.5}) {
      CameraModel m = shipped_model();
      m.bearings = sampling[0];
      m.radial_bins = sampling[1];
      m.noise.pixel_sigma = 80.0;
      m.noise.blur_sigma = blur;
      OmniCamera camera(m);
      cv::Mat clean, noisy;
      camera.render(s.scene(), kViewer, clean);
      camera.render(s.scene(), kViewer, noisy, std::uint64_t{3});
      EXPECT_FALSE(identical(clean, noisy));
      zeros += cv::countNonZero(noisy.reshape(1) == 0);
      full += cv::countNonZero(noisy.reshape(1) == 255);
      // (With blur the noise goes into the blurred levels, which last_levels() does not show:
      // the 8-bit frames are compared then.)
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        EXPECT_TRUE(same_levels_on_both_paths(camera, s.scene(), kViewer, seed))
            << sampling[0] << " x " << sampling[1] << ", blur " << blur << ", seed " << seed;
      }
      // Into a view of a larger image (a caller's ROI, not one run of bytes): the same frame,
      // and nothing written outside the view.
      cv::Mat canvas(m.bearings + 4, m.radial_bins + 6, CV_8UC3, cv::Scalar(7, 7, 7));
      cv::Mat view = canvas(cv::Rect(3, 2, m.radial_bins, m.bearings));
      camera.render(s.scene(), kViewer, view, std::uint64_t{9});
      cv::Mat whole;
      camera.render(s.scene(), kViewer, whole, std::uint64_t{9});
      EXPECT_TRUE(identical(view, whole)) << sampling[0] << " x " << sampling[1];
      cv::Mat outside = canvas.clone();
      outside(cv::Rect(3, 2, m.radial_bins, m.bearings)).setTo(cv::Scalar(7, 7, 7));
      EXPECT_EQ(cv::countNonZero(outside.reshape(1) != 7), 0)
          << sampling[0] << " x " << sampling[1];
    }
  }
  EXPECT_GT(zeros, 20);
  EXPECT_GT(full, 20);
}

TEST(Noise, GainAndWhiteBalanceShiftWholeChannels) {
  CameraModel m = shipped_model();
  m.noise.pixel_sigma = 0.0;
  m.noise.gain_sigma = 0.1;
  m.noise.white_balance_sigma = 0.05;
  OmniCamera camera(m);
  const FunctionFloor floor = spotted_floor({});
  cv::Mat noisy;
  camera.render(CameraScene{{}, {}, &floor}, kViewer, noisy, std::uint64_t{3});
  // Uniform floor, no pixel noise: each channel is one value over the whole image...
  std::vector<cv::Mat> channels;
  cv::split(noisy, channels);
  double lo, hi;
  for (const auto& ch : channels) {
    cv::minMaxLoc(ch, &lo, &hi);
    EXPECT_EQ(lo, hi);
  }
  // ... but not the clean 217 in all three.
  const cv::Vec3b p = noisy.at<cv::Vec3b>(0, 0);
  EXPECT_FALSE(p[0] == 217 && p[1] == 217 && p[2] == 217);
}

TEST(Noise, BlurSoftensEdgesAndKeepsBlobs) {
  CameraModel m = shipped_model();
  m.noise.pixel_sigma = 0.0;
  m.noise.gain_sigma = 0.0;
  m.noise.white_balance_sigma = 0.0;
  m.noise.blur_sigma = 2.0;
  OmniCamera camera(m);
  BusyScene s;
  cv::Mat sharp, blurred;
  camera.render(s.scene(), kViewer, sharp);
  camera.render(s.scene(), kViewer, blurred, std::uint64_t{1});
  EXPECT_FALSE(identical(sharp, blurred));
  const auto blobs = perceive(blurred, m);
  int green = 0, magenta = 0;
  for (const Blob& b : blobs) {
    green += b.colour == BlobColour::kGreen;
    magenta += b.colour == BlobColour::kMagenta;
  }
  EXPECT_EQ(green, 1) << describe(blobs);
  EXPECT_EQ(magenta, 1) << describe(blobs);
}

TEST(Noise, DefaultNoiseMakesNoFalseBlobs) {
  // 200 noisy frames of a blob-free scene (white and grey floor, dark block, robots).
  OmniCamera camera(shipped_model());
  const FunctionFloor floor([](const Eigen::Vector2d& p) {
    const float grey = p.x() > 0.2 ? 0.4f : 0.85f;
    return Rgb{grey, grey, grey};
  });
  SceneBox dark = lit_block(0.3, 0.15, BlobColour::kGreen);
  dark.has_leds = false;
  const std::vector<SceneBox> boxes = {dark};
  const std::vector<SceneCylinder> robots = {robot_at(at(-1.5, 0.12)), robot_at(at(2.0, 0.3))};
  core::RandomStream stream(11, "robot/0/camera");
  cv::Mat image;
  BlobDetector detector(camera.model());
  std::vector<Blob> blobs;
  int false_blobs = 0;
  for (int k = 0; k < 200; ++k) {
    camera.render(CameraScene{boxes, robots, &floor}, kViewer, image, stream);
    detector.detect(image, blobs);
    false_blobs += static_cast<int>(blobs.size());
    if (!blobs.empty() && false_blobs < 10)
      ADD_FAILURE() << "frame " << k << ": " << describe(blobs);
  }
  EXPECT_EQ(false_blobs, 0);
}

// ---------------------------------------------------------------------------------------------
// The real-image path

TEST(MirrorImage, RealImageOfTheSameSceneGivesTheSameBlobs) {
  // A fine polar rendering (1° × 1 px, as fine as the real sensor) drawn as a 352 × 288 mirror
  // image stands in for a real image; the default detector must read it like its own render.
  CameraModel fine = clean_model();
  fine.bearings = 360;
  fine.radial_bins = 78;
  OmniCamera fine_camera(fine);
  BusyScene s;
  cv::Mat polar_fine, mirror;
  fine_camera.render(s.scene(), kViewer, polar_fine);
  MirrorImageMapper(fine).to_mirror(polar_fine, mirror);
  ASSERT_EQ(mirror.cols, 352);
  ASSERT_EQ(mirror.rows, 288);

  const CameraModel m = clean_model();
  const auto from_real = perceive_mirror_image(mirror, m);
  OmniCamera camera(m);
  const auto from_render = look(camera, s.scene());
  ASSERT_EQ(from_real.size(), 2u) << describe(from_real);
  ASSERT_EQ(from_render.size(), 2u) << describe(from_render);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(from_real[k].colour, from_render[k].colour);
    EXPECT_LE(angle_error(from_real[k].angle, from_render[k].angle), 3.0 * kDegree);
    EXPECT_NEAR(from_real[k].distance, from_render[k].distance, 0.05 * from_render[k].distance);
  }
}

TEST(MirrorImage, FrontIsUpAndTheMaskIsBlack) {
  // With the shipped geometry (front up, not mirrored) a spot straight ahead is above the centre
  // and one to the left (bearing +90°) is left of it.
  const CameraModel m = clean_model();
  OmniCamera camera(m);
  const FunctionFloor floor = spotted_floor({{at(0.0, 0.15), 0.02}, {at(kPi / 2, 0.15), 0.02}});
  cv::Mat polar, mirror;
  camera.render(CameraScene{{}, {}, &floor}, kViewer, polar);
  MirrorImageMapper(m).to_mirror(polar, mirror);
  const double rho = m.radius_of(0.15);
  const auto ahead = mirror.at<cv::Vec3b>(static_cast<int>(143.5 - rho), 175);
  const auto left = mirror.at<cv::Vec3b>(143, static_cast<int>(175.5 - rho));
  const auto right = mirror.at<cv::Vec3b>(143, static_cast<int>(175.5 + rho));
  EXPECT_LT(ahead[1], 100);  // magenta: green is dark
  EXPECT_LT(left[1], 100);
  EXPECT_GT(right[1], 200);                                       // white floor
  EXPECT_EQ(mirror.at<cv::Vec3b>(143, 176), cv::Vec3b(0, 0, 0));  // self mask
}

TEST(MirrorImage, RejectsAnImageOfTheWrongSize) {
  const CameraModel m = clean_model();
  cv::Mat small(100, 100, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(perceive_mirror_image(small, m), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The photochromic floor

TEST(PhotochromicFloor, FreshTrailIsSeenAndFadesAway) {
  const auto material = photochromic::load_photochromic_material(
      core::ModelDocument::load_file(kModels / "floor/phormica.xml"));
  photochromic::PhotochromicField field(material, -0.6, 0.6, -0.85, 0.85, 0.005);
  // A 3 cm wide spot exposed for 0.3 s at 20 W/m² (the file's trail arithmetic).
  const Eigen::Vector2d centre = at(-0.7, 0.2);
  const auto middle = field.cell_at(centre);
  ASSERT_TRUE(middle.has_value());
  for (int dx = -3; dx <= 3; ++dx) {
    for (int dy = -3; dy <= 3; ++dy) {
      field.expose({middle->ix + dx, middle->iy + dy}, 20.0, 0.0, 0.3);
    }
  }
  PhotochromicFloor floor(field, {});
  OmniCamera camera(clean_model());
  floor.set_time(0.3);
  const auto fresh = look(camera, CameraScene{{}, {}, &floor});
  ASSERT_EQ(fresh.size(), 1u) << describe(fresh);
  EXPECT_EQ(fresh[0].colour, BlobColour::kMagenta);
  EXPECT_LE(angle_error(fresh[0].angle, -0.7), 5.0 * kDegree);
  EXPECT_NEAR(fresh[0].distance, 0.2, 0.02);
  floor.set_time(60.0);  // past the ~50 s the trail lasts
  const auto faded = look(camera, CameraScene{{}, {}, &floor});
  EXPECT_TRUE(faded.empty()) << describe(faded);
}

TEST(PhotochromicFloor, GreyPatchesDarkenTheBase) {
  const auto material = photochromic::load_photochromic_material(
      core::ModelDocument::load_file(kModels / "floor/phormica.xml"));
  photochromic::PhotochromicField field(material, -1.0, 1.0, -1.0, 1.0, 0.01);
  PhotochromicFloor floor(field, [](const Eigen::Vector2d& p) { return p.x() < 0 ? 0.5 : 1.0; });
  const std::vector<Eigen::Vector2d> points = {{-0.5, 0.0}, {0.5, 0.0}};
  std::vector<Rgb> out(2);
  floor.reflectance(points, out);
  EXPECT_FLOAT_EQ(out[0].g, 0.425f);
  EXPECT_FLOAT_EQ(out[1].g, 0.85f);
}

photochromic::PhotochromicMaterial phormica() {
  return photochromic::load_photochromic_material(
      core::ModelDocument::load_file(kModels / "floor/phormica.xml"));
}

// Exposes a (2 half + 1)² block of cells around `centre` for [t0, t1] at 20 W/m², returning the
// doses as the world would hand them to refresh().
std::vector<photochromic::CellDose> expose_square(photochromic::PhotochromicField& field,
                                                  const Eigen::Vector2d& centre, int half,
                                                  double t0, double t1) {
  std::vector<photochromic::CellDose> doses;
  const auto middle = field.cell_at(centre);
  for (int dx = -half; dx <= half; ++dx) {
    for (int dy = -half; dy <= half; ++dy) {
      doses.push_back({{middle->ix + dx, middle->iy + dy}, 20.0 * (t1 - t0)});
    }
  }
  field.expose(doses, t0, t1);
  return doses;
}

TEST(MirroredPhotochromicFloor, ReadsWhatTheFieldReads) {
  auto material = phormica();
  photochromic::PhotochromicField field(material, -0.6, 0.6, -0.85, 0.85, 0.005);
  // A grey patch edge on a cell edge, at a level the mirror stores exactly (153/255).
  auto grey = [](const Eigen::Vector2d& p) { return p.x() < 0.0 ? 0.6 : 1.0; };
  MirroredPhotochromicFloor mirror(field, grey, 0.0);
  PhotochromicFloor direct(field, grey);
  mirror.refresh(expose_square(field, {0.1, 0.1}, 4, 0.0, 0.3), 0.3);
  mirror.refresh(expose_square(field, {-0.2, 0.3}, 3, 1.0, 1.2), 1.2);
  // A second exposure of part of the first spot, later: the mirror must take the new state.
  mirror.refresh(expose_square(field, {0.11, 0.1}, 2, 5.0, 5.3), 5.3);
  core::RandomStream rng(4, "test/mirror");
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 400; ++k) {
    // Half of the points on the spots, the rest anywhere (and some off the field).
    const Eigen::Vector2d spot = k % 2 ? Eigen::Vector2d(0.1, 0.1) : Eigen::Vector2d(-0.2, 0.3);
    points.push_back(k % 4 < 2 ? Eigen::Vector2d(spot + Eigen::Vector2d(rng.uniform(-0.03, 0.03),
                                                                        rng.uniform(-0.03, 0.03)))
                               : Eigen::Vector2d(rng.uniform(-0.7, 0.7), rng.uniform(-0.9, 0.9)));
  }
  std::vector<Rgb> a(points.size()), b(points.size());
  for (double t : {5.3, 6.0, 20.0, 60.0, 2500.0}) {  // 2500 s: past an epoch rebase
    mirror.set_time(t);
    direct.set_time(t);
    mirror.reflectance(points, a);
    direct.reflectance(points, b);
    for (std::size_t k = 0; k < points.size(); ++k) {
      ASSERT_NEAR(a[k].r, b[k].r, 1e-6) << "t " << t << " point " << k;
      ASSERT_NEAR(a[k].g, b[k].g, 1e-6) << "t " << t << " point " << k;
      ASSERT_NEAR(a[k].b, b[k].b, 1e-6) << "t " << t << " point " << k;
    }
    const auto cell = *field.cell_at({0.11, 0.1});
    EXPECT_NEAR(mirror.coloured_fraction(cell), field.coloured_fraction(cell, t), 1e-6);
  }
  EXPECT_GT(field.coloured_fraction(*field.cell_at({0.11, 0.1}), 6.0),
            0.5);  // the test sees colour
}

TEST(MirroredPhotochromicFloor, Avx2AndPortableReadsAreBitIdentical) {
  const Avx2Restore restore;
  // Grey patch edges inside tiles (mixed-grey tiles), lit spots, points off the field, and
  // spans of every length mod 4 (the AVX2 pass takes 4 points at a time): the same bits.
  if (!core::simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the portable path runs";
  auto material = phormica();
  photochromic::PhotochromicField field(material, -0.6, 0.6, -0.85, 0.85, 0.006);
  auto grey = [](const Eigen::Vector2d& p) {
    return p.x() < 0.013 ? 0.6 : (p.y() > 0.2217 ? 0.3 : 1.0);
  };
  MirroredPhotochromicFloor mirror(field, grey, 0.0);
  mirror.refresh(expose_square(field, {0.01, 0.2}, 5, 0.0, 0.3), 0.3);
  mirror.refresh(expose_square(field, {-0.3, -0.5}, 3, 1.0, 1.2), 1.2);
  core::RandomStream rng(11, "test/mirror-avx2");
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 2001; ++k) {
    const double spread = k % 3 == 0 ? 0.05 : 0.7;
    const Eigen::Vector2d centre = k % 2 ? Eigen::Vector2d(0.01, 0.2) : Eigen::Vector2d(-0.3, -0.5);
    points.push_back(centre +
                     Eigen::Vector2d(rng.uniform(-spread, spread), rng.uniform(-spread, spread)));
  }
  long lit = 0, compared = 0;
  for (double t : {1.2, 10.0}) {
    mirror.set_time(t);
    for (std::size_t length : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{3},
                               std::size_t{5}, std::size_t{13}, points.size()}) {
      const std::span<const Eigen::Vector2d> span(points.data(), length);
      std::vector<Rgb> wide(length), portable(length);
      core::simd::allow_avx2(true);
      mirror.reflectance(span, wide);
      core::simd::allow_avx2(false);
      mirror.reflectance(span, portable);
      core::simd::allow_avx2(true);
      for (std::size_t k = 0; k < length; ++k) {
        ASSERT_EQ(std::memcmp(&wide[k], &portable[k], sizeof(Rgb)), 0)  // bits, not ==
            << "t " << t << " point " << k << " of " << length;
        lit += wide[k].g < 0.84f * wide[k].r;
        ++compared;
      }
    }
  }
  EXPECT_GT(lit, 100);  // the comparison covers coloured floor too
  EXPECT_GT(compared, 4000);
}

TEST(OmniCamera, Avx2AndPortableSlabTestsAgreeOnDegenerateRaysAndInsideABox) {
  // The boxes' slab test on its edge cases, from the origin looking along +x: rows 0 and 15
  // (bearings 0 and 90 degrees) run parallel to a face of an axis-aligned box (|dir| < 1e-12 on
  // one axis), with the viewer inside that slab (a hit) or outside it (a miss); both boxes
  // span the image's seam in runs of 4 rows or more; and a viewer standing inside a box (t0 < 0
  // on every row), or beside one whose line passes behind it. The same float levels on both
  // paths.
  if (!core::simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the portable path runs";
  const Avx2Restore restore;
  FunctionFloor floor([](const Eigen::Vector2d&) { return kWhite; });
  OmniCamera camera(shipped_model());
  auto box = [](double x, double y, double sx, double sy) {
    SceneBox b;
    b.x = x;
    b.y = y;
    b.z = 0.05;
    b.size_x = sx;
    b.size_y = sy;
    b.size_z = 0.1;
    b.has_leds = true;
    b.led = led_emission(BlobColour::kGreen);
    b.led_count = 2;
    return b;
  };
  const ViewerPose origin{0.0, 0.0, 0.0};
  const std::vector<std::vector<SceneBox>> cases = {
      {box(0.15, 0.0, 0.2, 0.2)},  // viewer inside the y slab of row 0, inside the x slab of row 15
      {box(0.25, 0.12, 0.4, 0.1)},  // row 0 parallel to the box, outside its y slab: a miss
      {box(0.0, 0.0, 0.2, 0.2)},    // the viewer inside the box
      {box(0.15, 0.0, 0.2, 0.2), box(0.25, 0.12, 0.4, 0.1), box(-0.2, -0.01, 0.05, 0.3)}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const CameraScene scene{cases[k], {}, &floor};
    EXPECT_TRUE(same_levels_on_both_paths(camera, scene, origin, 7 + k)) << "case " << k;
  }
  // A viewer beside a long thin box, inside its bounding circle (every row is tested): the rows
  // turned away from it meet its line behind the viewer (t0 < t1 < 0), which is no hit.
  const std::vector<SceneBox> beside = {box(0.1, 0.0, 0.4, 0.02)};
  EXPECT_TRUE(same_levels_on_both_paths(camera, CameraScene{beside, {}, &floor},
                                        ViewerPose{0.0, 0.05, 0.0}, 3))
      << "box behind the viewer";
  // The first case does show the box in row 0 and the second does not (the cases test what
  // they say).
  cv::Mat image;
  camera.render(CameraScene{cases[0], {}, &floor}, origin, image);
  const int column =
      camera.model().radial_bins / 3;  // the floor at ~12 cm: inside the box's x range
  const cv::Vec3b near_box = image.at<cv::Vec3b>(0, column);
  camera.render(CameraScene{cases[1], {}, &floor}, origin, image);
  const cv::Vec3b past_box = image.at<cv::Vec3b>(0, column);
  EXPECT_LT(near_box[0], 200) << "row 0 sees the first box (grey, not the white floor)";
  EXPECT_GT(past_box[0], 190) << "row 0 misses the second box";
}

// A swarm-like scene: walls (some lit, one with LED
// patches), robots, a white floor with a mid-grey (0.5) and a black part, and with `trails`
// twelve trails of different ages on the mirrored floor.
struct SwarmScene {
  photochromic::PhotochromicMaterial material = phormica();
  photochromic::PhotochromicField field{material, -0.6, 0.6, -0.85, 0.85, 0.006};
  MirroredPhotochromicFloor mirror{field,
                                   [](const Eigen::Vector2d& p) {
                                     return p.x() > 0.25 ? 0.5 : (p.y() < -0.5 ? 0.0 : 1.0);
                                   },
                                   0.0};
  std::vector<SceneBox> boxes;
  std::vector<SceneCylinder> robots;

  explicit SwarmScene(bool trails) {
    if (trails) {
      for (int k = 0; k < 12; ++k) {
        const Eigen::Vector2d c(-0.5 + 0.09 * k, 0.6 * std::sin(0.7 * k));
        mirror.refresh(expose_square(field, c, 4 + k % 3, 0.1 * k, 0.1 * k + 0.3), 0.1 * k + 0.3);
      }
    }
    mirror.set_time(5.0);
    for (int k = 0; k < 8; ++k) {
      SceneBox wall;
      const double a = k * kPi / 4.0;
      wall.x = 0.55 * std::cos(a);
      wall.y = 0.8 * std::sin(a);
      wall.z = 0.05;
      wall.yaw = a + 0.5 * kPi;
      wall.size_x = 0.4;
      wall.size_y = 0.01;
      wall.size_z = 0.1;
      wall.has_leds = k % 3 == 0 || k == 5;
      wall.led = led_emission(k % 2 ? BlobColour::kGreen : BlobColour::kBlue);
      if (k == 5) {  // LED patches along the long side (the entry-face test)
        wall.led_count = 3;
        wall.led_width = 0.06;
      }
      boxes.push_back(wall);
    }
    for (int k = 0; k < 7; ++k)
      robots.push_back(robot_at({-0.4 + 0.13 * k, 0.3 * std::cos(1.3 * k)}));
  }
  CameraScene scene() const { return {boxes, robots, &mirror}; }
};

TEST(OmniCamera, Avx2AndPortableFramesAreBitIdentical) {
  const Avx2Restore restore;
  // A swarm-like scene (walls, lit blocks, robots, grey patches, trails on the mirrored floor)
  // from 60 random poses, with the shipped noise: the same 8-bit frames and blobs on both paths.
  if (!core::simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the portable path runs";
  const SwarmScene swarm(true);
  const CameraScene scene = swarm.scene();
  OmniCamera camera(shipped_model());
  BlobDetector detector(camera.model());
  core::RandomStream poses(3, "test/avx2-frames");
  long magenta = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const ViewerPose pose{poses.uniform(-0.5, 0.5), poses.uniform(-0.7, 0.7),
                          poses.uniform(-kPi, kPi)};
    cv::Mat wide, portable;
    std::vector<Blob> wide_blobs, portable_blobs;
    core::simd::allow_avx2(true);
    camera.render(scene, pose, wide, static_cast<std::uint64_t>(trial));
    const cv::Mat wide_levels = camera.last_levels().clone();
    detector.detect(wide, wide_blobs);
    core::simd::allow_avx2(false);
    camera.render(scene, pose, portable, static_cast<std::uint64_t>(trial));
    const cv::Mat& portable_levels = camera.last_levels();
    detector.detect(portable, portable_blobs);
    core::simd::allow_avx2(true);
    // The float levels bit for bit (a one-ulp difference would mostly vanish in 8 bits).
    ASSERT_EQ(wide_levels.total() * wide_levels.elemSize(),
              portable_levels.total() * portable_levels.elemSize());
    ASSERT_EQ(std::memcmp(wide_levels.data, portable_levels.data,
                          wide_levels.total() * wide_levels.elemSize()),
              0)
        << "trial " << trial;
    ASSERT_TRUE(identical(wide, portable)) << "trial " << trial;
    ASSERT_EQ(describe(wide_blobs), describe(portable_blobs)) << "trial " << trial;
    for (const Blob& b : wide_blobs) magenta += b.colour == BlobColour::kMagenta;
  }
  EXPECT_GT(magenta, 20);  // the frames show trails
}

TEST(MirroredPhotochromicFloor, RefreshFromTheLastBatchEqualsRefreshFromItsDoses) {
  auto material = phormica();
  photochromic::PhotochromicField a(material, -0.6, 0.6, -0.85, 0.85, 0.005);
  photochromic::PhotochromicField b(material, -0.6, 0.6, -0.85, 0.85, 0.005);
  MirroredPhotochromicFloor by_doses(a, {}, 0.0);
  MirroredPhotochromicFloor by_batch(b, {}, 0.0);
  for (const auto& [centre, t0, t1] : {std::tuple{Eigen::Vector2d(0.1, 0.1), 0.0, 0.3},
                                       std::tuple{Eigen::Vector2d(0.12, 0.1), 0.3, 0.4},
                                       std::tuple{Eigen::Vector2d(-0.3, 0.2), 2.0, 2.1}}) {
    by_doses.refresh(expose_square(a, centre, 3, t0, t1), t1);
    expose_square(b, centre, 3, t0, t1);
    by_batch.refresh_last_batch(t1);
  }
  for (double t : {2.1, 30.0}) {
    by_doses.set_time(t);
    by_batch.set_time(t);
    for (const auto& p : {Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d(0.12, 0.11),
                          Eigen::Vector2d(-0.3, 0.2), Eigen::Vector2d(0.5, 0.5)}) {
      const auto cell = *a.cell_at(p);
      EXPECT_EQ(by_doses.coloured_fraction(cell), by_batch.coloured_fraction(cell)) << t;
    }
  }
  EXPECT_GT(by_batch.coloured_fraction(*b.cell_at({0.1, 0.1})), 0.0);
  // A zero dose on a cell never lit is no exposure: the mirror stays consistent with the field.
  const std::vector<photochromic::CellDose> nothing = {{*a.cell_at({0.4, 0.4}), 0.0}};
  a.expose(nothing, 2.1, 2.2);
  by_doses.refresh(nothing, 2.2);
  EXPECT_NO_THROW(by_doses.set_time(40.0));
  EXPECT_EQ(by_doses.coloured_fraction(*a.cell_at({0.4, 0.4})), 0.0);
  // After another kind of change there is no batch to re-read: an error, not a stale mirror.
  b.expose(*b.cell_at({0.0, 0.0}), 10.0, 3.0, 3.1);
  EXPECT_THROW(by_batch.refresh_last_batch(3.1), std::logic_error);
}

TEST(MirroredPhotochromicFloor, FollowsATemperatureChange) {
  auto material = phormica();
  material.arrhenius = true;
  photochromic::PhotochromicField field(material, -0.5, 0.5, -0.5, 0.5, 0.01);
  MirroredPhotochromicFloor mirror(field, {}, 0.0);
  mirror.refresh(expose_square(field, {0.0, 0.0}, 2, 0.0, 0.3), 0.3);
  field.set_temperature(308.15, 2.0);  // 10 K warmer: fades ~2.8 times faster
  mirror.set_time(10.0);
  const auto cell = *field.cell_at({0.0, 0.0});
  EXPECT_NEAR(mirror.coloured_fraction(cell), field.coloured_fraction(cell, 10.0), 1e-6);
}

TEST(MirroredPhotochromicFloor, ForgetsTheCellsTheFieldReleases) {
  auto material = phormica();
  photochromic::PhotochromicField field(material, -0.5, 0.5, -0.5, 0.5, 0.01);
  field.set_release(1e-6, 10.0);
  MirroredPhotochromicFloor mirror(field, {}, 0.0);
  mirror.refresh(expose_square(field, {0.0, 0.0}, 2, 0.0, 0.3), 0.3);
  mirror.refresh(expose_square(field, {0.3, 0.3}, 1, 300.0, 300.3), 300.3);
  const auto released = field.release_faded(400.0);  // the first square only: 25 cells
  ASSERT_EQ(released.size(), 25u);
  mirror.forget(released);
  mirror.set_time(400.0);  // counts agree again: no "cells touched but not mirrored"
  const auto first = *field.cell_at({0.0, 0.0});
  const auto second = *field.cell_at({0.3, 0.3});
  EXPECT_EQ(mirror.coloured_fraction(first), 0.0);
  EXPECT_NEAR(mirror.coloured_fraction(second), field.coloured_fraction(second, 400.0), 1e-6);
  EXPECT_GT(mirror.coloured_fraction(second), 1e-4);
  // The released square reads white, as the field's own reads do.
  const std::vector<Eigen::Vector2d> points = {{0.0, 0.0}, {0.5 * 0.01, 0.0}};
  std::vector<Rgb> out(points.size());
  mirror.reflectance(points, out);
  PhotochromicFloor direct(field, {});
  direct.set_time(400.0);
  std::vector<Rgb> expected(points.size());
  direct.reflectance(points, expected);
  for (std::size_t k = 0; k < points.size(); ++k) {
    EXPECT_EQ(out[k].r, expected[k].r);
    EXPECT_EQ(out[k].g, expected[k].g);
    EXPECT_NEAR(out[k].g, material.white_reflectance[1], 1e-6);
  }
}

TEST(MirroredPhotochromicFloor, AnExposureWithoutRefreshIsReported) {
  auto material = phormica();
  photochromic::PhotochromicField field(material, -0.5, 0.5, -0.5, 0.5, 0.01);
  MirroredPhotochromicFloor mirror(field, {}, 0.0);
  expose_square(field, {0.0, 0.0}, 1, 0.0, 0.3);
  try {
    mirror.set_time(1.0);
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("9 cells touched by UV but 0 were mirrored"));
  }
}

TEST(MirroredPhotochromicFloor, CameraSeesTheSameTrailThroughEitherFloor) {
  auto material = phormica();
  photochromic::PhotochromicField field(material, -0.6, 0.6, -0.85, 0.85, 0.005);
  MirroredPhotochromicFloor mirror(field, {}, 0.0);
  mirror.refresh(expose_square(field, at(2.2, 0.18), 3, 0.0, 0.3), 0.3);
  PhotochromicFloor direct(field, {});
  OmniCamera camera(clean_model());
  for (double t : {1.0, 30.0}) {
    mirror.set_time(t);
    direct.set_time(t);
    cv::Mat a, b;
    camera.render(CameraScene{{}, {}, &mirror}, kViewer, a);
    camera.render(CameraScene{{}, {}, &direct}, kViewer, b);
    EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 1.0);  // at most a rounding step
    const auto blobs = perceive(a, camera.model());
    ASSERT_EQ(blobs.size(), 1u) << describe(blobs);
    EXPECT_LE(angle_error(blobs[0].angle, 2.2), 5.0 * kDegree);
  }
}

// ---------------------------------------------------------------------------------------------
// Perception's fused HSV pass against OpenCV

TEST(Perception, FusedMasksEqualCvtColorAndInRangeForEveryColour) {
  const Avx2Restore restore;
  // All 2^24 RGB values, one 256 × 256 image per red level, every window of the shipped model
  // plus a wrapping and a narrow one; through the AVX2 pass (where the CPU has it) and the
  // portable one.
  for (const bool avx2 : {true, false}) {
    SCOPED_TRACE(avx2 ? "AVX2 allowed" : "portable");
    core::simd::allow_avx2(avx2);
    if (avx2 && !core::simd::avx2())
      std::printf("this CPU has no AVX2: both rounds are portable\n");
    CameraModel m = clean_model();
    BlobDetector detector(m);
    std::vector<ColourWindow> windows(m.windows.begin(), m.windows.end());
    ColourWindow odd;
    odd.hue_min = 177;
    odd.hue_max = 2;
    odd.saturation_min = 1;
    odd.value_min = 1;
    windows.push_back(odd);
    cv::Mat image(256, 256, CV_8UC3), fused, reference;
    long mismatches = 0;
    for (int r = 0; r < 256; ++r) {
      for (int g = 0; g < 256; ++g) {
        for (int b = 0; b < 256; ++b)
          image.at<cv::Vec3b>(g, b) =
              cv::Vec3b(static_cast<uchar>(r), static_cast<uchar>(g), static_cast<uchar>(b));
      }
      for (std::size_t w = 0; w < windows.size(); ++w) {
        CameraModel one = m;
        one.windows[0] = windows[w];
        BlobDetector single(one);
        single.colour_mask(image, BlobColour::kRed, fused);
        colour_mask_opencv(image, windows[w], reference);
        mismatches += cv::countNonZero(fused != reference);
      }
    }
    EXPECT_EQ(mismatches, 0);
  }
  core::simd::allow_avx2(true);
}

TEST(Perception, Avx2AndPortableClassifyAgreeOnAnyWidthAndOnRoiViews) {
  const Avx2Restore restore;
  // Widths that are not multiples of 8 (the AVX2 pass hands the rest of a row to the portable
  // loop), views into a larger image (rows not continuous), and noisy magenta, grey and LED
  // pixels: the same mask for every colour and the same blobs on both paths.
  if (!core::simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the portable path runs";
  core::RandomStream rng(5, "test/classify-avx2");
  const cv::Vec3b palette[] = {{255, 0, 0},     {0, 255, 0},     {0, 0, 255},   {200, 120, 190},
                               {217, 217, 217}, {120, 120, 120}, {255, 0, 255}, {30, 30, 30}};
  long set_pixels = 0;
  for (const int bins : {26, 31, 9, 7}) {
    CameraModel m = clean_model();
    m.radial_bins = bins;
    ASSERT_TRUE(m.validate().empty());
    for (auto& w : m.windows) w.min_area = 0.0;
    BlobDetector detector(m);
    for (int trial = 0; trial < 40; ++trial) {
      cv::Mat big(m.bearings + 3, bins + 5, CV_8UC3);
      for (int y = 0; y < big.rows; ++y) {
        for (int x = 0; x < big.cols; ++x) {
          cv::Vec3b c = palette[static_cast<int>(rng.uniform() * 8) % 8];
          for (int ch = 0; ch < 3; ++ch) {
            c[ch] = cv::saturate_cast<uchar>(c[ch] + rng.uniform(-12.0, 12.0));
          }
          big.at<cv::Vec3b>(y, x) = c;
        }
      }
      const bool view = trial % 2 == 1;
      const cv::Mat image = view ? big(cv::Rect(2, 1, bins, m.bearings))
                                 : big(cv::Rect(0, 0, bins, m.bearings)).clone();
      ASSERT_EQ(image.isContinuous(), !view);
      for (int c = 0; c < kBlobColours; ++c) {
        cv::Mat wide, portable;
        core::simd::allow_avx2(true);
        detector.colour_mask(image, static_cast<BlobColour>(c), wide);
        core::simd::allow_avx2(false);
        detector.colour_mask(image, static_cast<BlobColour>(c), portable);
        ASSERT_TRUE(identical(wide, portable))
            << bins << " bins, trial " << trial << ", colour " << c;
        set_pixels += cv::countNonZero(wide);
      }
      if (!view) {  // detect() takes whole polar images only
        std::vector<Blob> wide_blobs, portable_blobs;
        core::simd::allow_avx2(true);
        detector.detect(image, wide_blobs);
        core::simd::allow_avx2(false);
        detector.detect(image, portable_blobs);
        ASSERT_EQ(describe(wide_blobs), describe(portable_blobs))
            << bins << " bins, trial " << trial;
      }
      core::simd::allow_avx2(true);
    }
  }
  EXPECT_GT(set_pixels, 10000);  // the windows do select pixels
}

TEST(FastAngle, Atan2IsWithinItsBoundAndAsinBoundIsAbove) {
  // The culling of OmniCamera::row_span relies on these bounds; the rows it keeps are tested
  // exactly, so the image does not depend on the approximation as long as they hold.
  double worst = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double angle = -kPi + 2.0 * kPi * k / 200000.0;
    for (double r : {1e-6, 0.37, 2.5}) {
      const double y = r * std::sin(angle);
      const double x = r * std::cos(angle);
      worst = std::max(worst, angle_error(fast_angle::atan2(y, x), std::atan2(y, x)));
    }
  }
  EXPECT_LT(worst, 0.0016);  // the published 0.0015, below the margin kAtan2Error
  EXPECT_LT(worst, fast_angle::kAtan2Error);
  EXPECT_GT(worst, 1e-4);  // an approximation, not libm: the margin is needed
  for (int k = 0; k <= 100000; ++k) {
    const double x = k / 100000.0;
    EXPECT_GE(fast_angle::asin_upper(x), std::asin(x)) << x;
  }
  EXPECT_LT(fast_angle::asin_upper(0.1) - std::asin(0.1), 1e-5);  // tight where it matters
}

// The labelling by the book: each colour's mask (cv::cvtColor + cv::inRange), components by
// cv::connectedComponents, joined across the seam, areas and centroids in the real image.
std::vector<Blob> blobs_by_opencv(const cv::Mat& polar, const CameraModel& m) {
  std::vector<Blob> blobs;
  const int rows = m.bearings;
  const int cols = m.radial_bins;
  const double step_phi = 2.0 * kPi / rows;
  for (int c = 0; c < kBlobColours; ++c) {
    const ColourWindow& w = m.windows[c];
    cv::Mat mask, labels;
    colour_mask_opencv(polar, w, mask);
    const int n = cv::connectedComponents(mask, labels, m.connectivity, CV_32S);
    std::vector<int> parent(n);
    for (int k = 0; k < n; ++k) parent[k] = k;
    auto find = [&](int a) {
      while (parent[a] != a) a = parent[a];
      return a;
    };
    auto join = [&](int a, int b) {
      if (a == 0 || b == 0) return;
      a = find(a);
      b = find(b);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    };
    for (int i = 0; i < cols; ++i) {
      join(labels.at<int>(0, i), labels.at<int>(rows - 1, i));
      if (m.connectivity == 8 && i > 0) join(labels.at<int>(0, i), labels.at<int>(rows - 1, i - 1));
      if (m.connectivity == 8 && i + 1 < cols) {
        join(labels.at<int>(0, i), labels.at<int>(rows - 1, i + 1));
      }
    }
    std::vector<double> area(n, 0.0), sx(n, 0.0), sy(n, 0.0);
    for (int j = 0; j < rows; ++j) {
      for (int i = 0; i < cols; ++i) {
        const int l = labels.at<int>(j, i);
        if (l == 0) continue;
        const int root = find(l);
        const double rho = m.column_radius(i);
        const double a = rho * m.radial_step() * step_phi;
        area[root] += a;
        sx[root] += a * rho * std::cos(m.row_bearing(j));
        sy[root] += a * rho * std::sin(m.row_bearing(j));
      }
    }
    for (int k = 1; k < n; ++k) {
      if (find(k) != k || area[k] < w.min_area || area[k] > w.max_area) continue;
      Blob b;
      b.colour = static_cast<BlobColour>(c);
      b.area = area[k];
      b.pixel_radius = std::hypot(sx[k] / area[k], sy[k] / area[k]);
      b.angle = std::atan2(sy[k], sx[k]);
      b.distance = m.distance_at_height(b.pixel_radius, w.height);
      blobs.push_back(b);
    }
  }
  return blobs;
}

TEST(Perception, RunLabellingFindsTheComponentsOfOpenCvsLabelling) {
  // Random images of patches of LED colours, pheromone magenta, white and grey, down to single
  // pixels and touching the seam, with 4 and 8 neighbours and with rows longer than 64 pixels:
  // the same blobs (set, area and centroid to rounding) as labelling the masks with
  // cv::connectedComponents.
  const cv::Vec3b palette[] = {{255, 0, 0},    {0, 255, 0},     {0, 0, 255},     {255, 255, 0},
                               {180, 90, 160}, {217, 217, 217}, {120, 120, 120}, {255, 0, 255}};
  core::RandomStream rng(7, "labelling");
  long compared = 0;
  for (const auto& [connectivity, bins] : {std::pair{4, 26}, std::pair{8, 26}, std::pair{8, 150}}) {
    CameraModel m = clean_model();
    m.connectivity = connectivity;
    m.radial_bins = bins;  // 150: rows of three 64-bit words
    ASSERT_TRUE(m.validate().empty());
    for (auto& w : m.windows) w.min_area = 0.0;  // keep every component, single pixels too
    BlobDetector detector(m);
    for (int trial = 0; trial < 400; ++trial) {
      cv::Mat image(m.bearings, m.radial_bins, CV_8UC3, cv::Scalar(217, 217, 217));
      const int patches = 1 + static_cast<int>(rng.uniform() * 40);
      const double fill = rng.uniform();
      for (int p = 0; p < patches; ++p) {
        const cv::Vec3b colour = palette[static_cast<int>(rng.uniform() * 8) % 8];
        const int j0 = static_cast<int>(rng.uniform() * m.bearings);
        const int i0 = static_cast<int>(rng.uniform() * m.radial_bins);
        const int h = 1 + static_cast<int>(rng.uniform() * 6);
        const int w = 1 + static_cast<int>(rng.uniform() * (bins > 64 ? 70 : 6));
        for (int dj = 0; dj < h; ++dj) {
          for (int di = 0; di < w && i0 + di < m.radial_bins; ++di) {
            if (rng.uniform() < fill) image.at<cv::Vec3b>((j0 + dj) % m.bearings, i0 + di) = colour;
          }
        }
      }
      std::vector<Blob> ours;
      detector.detect(image, ours);
      auto theirs = blobs_by_opencv(image, m);
      // Every blob of ours matches one of theirs (colour, area, bearing and distance to
      // rounding), each used once.
      ASSERT_EQ(ours.size(), theirs.size())
          << "trial " << trial << ", " << connectivity << " neighbours";
      std::vector<bool> used(theirs.size(), false);
      for (const Blob& a : ours) {
        bool found = false;
        for (std::size_t k = 0; k < theirs.size() && !found; ++k) {
          const Blob& b = theirs[k];
          if (used[k] || a.colour != b.colour || std::abs(a.area - b.area) > 1e-9 * b.area ||
              angle_error(a.angle, b.angle) > 1e-9 ||
              std::abs(a.distance - b.distance) > 1e-9 * b.distance) {
            continue;
          }
          used[k] = true;
          found = true;
        }
        EXPECT_TRUE(found) << "trial " << trial << ": no match for " << describe({a}) << " in "
                           << describe(theirs);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 5000);
}

// ---------------------------------------------------------------------------------------------
// The model file loader

std::vector<std::string> valid_lines() {
  return {
      R"(<?xml version="1.0"?>)",
      R"(<camera name="test">)",
      R"(  <mount height="0.122"/>)",
      R"(  <projection alpha_cm="1.25455" beta="1.03848" mirror_radius="140" self_mask_distance="0.045"/>)",
      R"(  <sampling bearings="60" radial_bins="26" outer_radius="112"/>)",
      R"(  <mirror_image width="352" height="288" centre_x="175.5" centre_y="143.5" forward_angle="1.5707963" mirrored="false"/>)",
      R"(  <radiometry illumination="1" exposure="1" led_radiance="1"/>)",
      R"(  <noise enabled="true" pixel_sigma="2" gain_sigma="0.03" white_balance_sigma="0.01" blur_sigma="0"/>)",
      R"(  <blobs connectivity="8">)",
      R"(    <colour name="red" hue_min="170" hue_max="10" saturation_min="100" saturation_max="255" value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>)",
      R"(    <colour name="yellow" hue_min="20" hue_max="40" saturation_min="100" saturation_max="255" value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>)",
      R"(    <colour name="green" hue_min="45" hue_max="75" saturation_min="100" saturation_max="255" value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>)",
      R"(    <colour name="cyan" hue_min="80" hue_max="100" saturation_min="100" saturation_max="255" value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>)",
      R"(    <colour name="blue" hue_min="105" hue_max="130" saturation_min="100" saturation_max="255" value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>)",
      R"(    <colour name="magenta" hue_min="135" hue_max="168" saturation_min="30" saturation_max="255" value_min="120" value_max="255" min_area="10" max_area="100000" height="0"/>)",
      R"(  </blobs>)",
      R"(</camera>)",
  };
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// Replaces `from` by `to` in line `line` (1-based).
std::vector<std::string> edited(int line, const std::string& from, const std::string& to) {
  auto lines = valid_lines();
  auto& l = lines.at(line - 1);
  const auto at_pos = l.find(from);
  EXPECT_NE(at_pos, std::string::npos) << from;
  if (at_pos != std::string::npos) l.replace(at_pos, from.size(), to);
  return lines;
}

// The ModelError message of loading `text` as "bad.xml", or "" if it loads.
std::string load_error(const std::string& text) {
  try {
    load_camera_model(core::ModelDocument::parse(text, "bad.xml"));
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(CameraModelFile, ValidTextLoadsLikeTheShippedFile) {
  const CameraModel a = load_camera_model(core::ModelDocument::parse(join(valid_lines()), "ok"));
  const CameraModel b = shipped_model();
  EXPECT_EQ(a.bearings, b.bearings);
  EXPECT_EQ(a.radial_bins, b.radial_bins);
  EXPECT_DOUBLE_EQ(a.outer_radius, b.outer_radius);
  for (int c = 0; c < kBlobColours; ++c) {
    EXPECT_EQ(a.windows[c].hue_min, b.windows[c].hue_min) << c;
    EXPECT_EQ(a.windows[c].hue_max, b.windows[c].hue_max) << c;
    EXPECT_EQ(a.windows[c].saturation_min, b.windows[c].saturation_min) << c;
  }
}

TEST(CameraModelFile, BadNumbersAreReportedWithTheirLine) {
  EXPECT_THAT(load_error(join(edited(4, R"(beta="1.03848")", R"(beta="1")"))),
              HasSubstr("bad.xml:4: <projection> attribute 'beta' = '1': must be > 1"));
  EXPECT_THAT(load_error(join(edited(3, R"(height="0.122")", R"(height="-0.1")"))),
              HasSubstr("bad.xml:3: <mount> attribute 'height' = '-0.1': must be in (0, 1]"));
  EXPECT_THAT(load_error(join(edited(5, R"(bearings="60")", R"(bearings="7.5")"))),
              HasSubstr("bad.xml:5: <sampling> attribute 'bearings' = '7.5': not an integer"));
  EXPECT_THAT(load_error(join(edited(5, R"(bearings="60")", R"(bearings="4")"))),
              HasSubstr("bad.xml:5: <sampling> attribute 'bearings' = '4': must be in [8, 4096]"));
  EXPECT_THAT(load_error(join(edited(8, R"(pixel_sigma="2")", R"(pixel_sigma="abc")"))),
              HasSubstr("bad.xml:8: <noise> attribute 'pixel_sigma' = 'abc': not a number"));
  EXPECT_THAT(load_error(join(edited(12, R"(hue_min="45")", R"(hue_min="200")"))),
              HasSubstr("bad.xml:12: <colour> attribute 'hue_min' = '200': must be in [0, 180]"));
}

TEST(CameraModelFile, InconsistentValuesAreReportedWithTheirLine) {
  EXPECT_THAT(load_error(join(edited(5, R"(outer_radius="112")", R"(outer_radius="150")"))),
              HasSubstr("bad.xml:5: <sampling> attribute 'outer_radius' = '150': must be <= the "
                        "mirror radius (140 px)"));
  EXPECT_THAT(load_error(join(edited(5, R"(outer_radius="112")", R"(outer_radius="30")"))),
              HasSubstr("bad.xml:5: <sampling> attribute 'outer_radius' = '30': must be > the "
                        "self mask's radius"));
  EXPECT_THAT(load_error(join(edited(11, R"(saturation_max="255")", R"(saturation_max="90")"))),
              HasSubstr("bad.xml:11: <colour> attribute 'saturation_min' = '100': must be <= "
                        "saturation_max (90)"));
  EXPECT_THAT(load_error(join(edited(13, R"(max_area="100000")", R"(max_area="5")"))),
              HasSubstr("bad.xml:13: <colour> attribute 'max_area' = '5': must be >= min_area"));
  EXPECT_THAT(load_error(join(edited(14, R"(height="0.067")", R"(height="0.2")"))),
              HasSubstr("bad.xml:14: <colour> attribute 'height' = '0.2': must be < the camera "
                        "height"));
  EXPECT_THAT(load_error(join(edited(9, R"(connectivity="8")", R"(connectivity="6")"))),
              HasSubstr("bad.xml:9: <blobs> attribute 'connectivity' = '6': must be 4 or 8"));
}

TEST(CameraModelFile, EveryProblemOfAFileIsReportedAtOnce) {
  auto lines = edited(4, R"(beta="1.03848")", R"(beta="0.9")");
  lines[7].replace(lines[7].find(R"(gain_sigma="0.03")"), 17, R"(gain_sigma="2")");
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error, HasSubstr("bad.xml:4: <projection> attribute 'beta'"));
  EXPECT_THAT(error,
              HasSubstr("bad.xml:8: <noise> attribute 'gain_sigma' = '2': must be in [0, 1]"));
}

TEST(CameraModelFile, ColoursMustEachAppearOnce) {
  // Line 13 (cyan) turned into a second green.
  const std::string twice = load_error(join(edited(13, R"(name="cyan")", R"(name="green")")));
  EXPECT_THAT(twice,
              HasSubstr("bad.xml:13: <colour name=\"green\"> appears twice (first at line 12)"));
  EXPECT_THAT(twice, HasSubstr("bad.xml:9: <blobs> is missing <colour name=\"cyan\">"));
  const std::string unknown = load_error(join(edited(13, R"(name="cyan")", R"(name="violet")")));
  EXPECT_THAT(unknown,
              HasSubstr("bad.xml:13: <colour> attribute 'name' = 'violet': must be one of"));
  EXPECT_THAT(unknown, Not(HasSubstr("appears twice")));
}

TEST(CameraModelFile, UnknownAndMissingNamesAreReported) {
  EXPECT_THAT(load_error(join(edited(7, R"(exposure="1")", R"(exposure="1" iso="100")"))),
              HasSubstr("bad.xml:7: <radiometry> has unknown attribute 'iso'"));
  auto lines = valid_lines();
  lines.erase(lines.begin() + 5);  // <mirror_image>
  EXPECT_THAT(load_error(join(lines)),
              HasSubstr("bad.xml:2: <camera> is missing required element <mirror_image>"));
  EXPECT_THAT(load_error(join(edited(3, R"(height="0.122")", R"(hieght="0.122")"))),
              HasSubstr("bad.xml:3: <mount> is missing required attribute 'height'"));
}

TEST(CameraModelFile, NoiseIsOptional) {
  auto lines = valid_lines();
  lines.erase(lines.begin() + 7);  // <noise>
  const CameraModel m = load_camera_model(core::ModelDocument::parse(join(lines), "quiet.xml"));
  EXPECT_FALSE(m.noise.enabled);
}

TEST(CameraModelFile, OverridesOfTheShippedFileAreNamedInTheError) {
  auto document = core::ModelDocument::load_file(kModels / "optics/camera.xml");
  ASSERT_TRUE(document.apply_override("camera.sampling.bearings", "3"));
  try {
    load_camera_model(document);
    FAIL() << "expected core::ModelError";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera.xml:"));
    EXPECT_THAT(e.what(), HasSubstr("(from --set camera.sampling.bearings): must be in [8, 4096]"));
  }
}

TEST(CameraModelCode, ValidateNamesFieldValueAndRule) {
  CameraModel m = shipped_model();
  m.bearings = 4;
  m.windows[static_cast<int>(BlobColour::kBlue)].value_min = 300;
  const auto problems = m.validate();
  EXPECT_THAT(problems, ::testing::Contains(HasSubstr("bearings = 4: must be in [8, 4096]")));
  EXPECT_THAT(problems,
              ::testing::Contains(HasSubstr("windows.blue.value_min = 300: must be in [0, 255]")));
  EXPECT_THROW(OmniCamera camera(m), std::invalid_argument);
  EXPECT_THROW(BlobDetector detector(m), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Frames for perception only (OmniCamera::render_for_blobs)

// Whether two images have the same pixels in every colour's window.
bool same_windows(BlobDetector& detector, const cv::Mat& a, const cv::Mat& b) {
  for (int c = 0; c < kBlobColours; ++c) {
    cv::Mat mask_a, mask_b;
    detector.colour_mask(a, static_cast<BlobColour>(c), mask_a);
    detector.colour_mask(b, static_cast<BlobColour>(c), mask_b);
    if (!identical(mask_a, mask_b)) return false;
  }
  return true;
}

TEST(BlobFrames, HaveTheFullFramesWindowsAndBlobs) {
  // 60 random poses in the swarm scene, without and with trails, with the shipped noise and
  // without noise, on both paths: every pixel in the same windows as in render()'s image with
  // the same noise, hence the same blobs; and the plain floor mostly left black.
  const Avx2Restore restore;
  for (const bool trails : {false, true}) {
    SwarmScene swarm(trails);
    const CameraScene scene = swarm.scene();
    // The shipped noise, none, and a noisier camera whose noise often brings the mid-grey and
    // the faded trails into the pheromone's window (so a bound that left them out would show).
    for (const int noise : {1, 0, 2}) {
      const bool noisy = noise > 0;
      CameraModel model = noisy ? shipped_model() : clean_model();
      if (noise == 2) {
        model.noise.pixel_sigma = 5.0;
        model.noise.white_balance_sigma = 0.03;
      }
      OmniCamera camera(model);
      BlobDetector detector(camera.model());
      core::RandomStream poses(5, "test/blob-frames");
      long black = 0, pixels = 0, blobs = 0, in_windows = 0;
      for (int trial = 0; trial < 60; ++trial) {
        const ViewerPose pose{poses.uniform(-0.5, 0.5), poses.uniform(-0.7, 0.7),
                              poses.uniform(-kPi, kPi)};
        for (const bool wide : {true, false}) {
          if (wide && !core::simd::avx2()) continue;
          core::simd::allow_avx2(wide);
          cv::Mat full, fast;
          core::RandomStream a(static_cast<std::uint64_t>(trial)), b(static_cast<std::uint64_t>(trial));
          if (noisy) {
            camera.render(scene, pose, full, a);
            camera.render_for_blobs(scene, pose, fast, b);
          } else {
            camera.render(scene, pose, full);
            camera.render_for_blobs(scene, pose, fast);
          }
          const std::string where = "trails " + std::to_string(trails) + ", noise " +
                                    std::to_string(noise) + ", avx2 " + std::to_string(wide) +
                                    ", trial " + std::to_string(trial);
          ASSERT_TRUE(same_windows(detector, full, fast)) << where;
          std::vector<Blob> full_blobs, fast_blobs;
          detector.detect(full, full_blobs);
          detector.detect(fast, fast_blobs);
          ASSERT_EQ(describe(full_blobs), describe(fast_blobs)) << where;
          blobs += static_cast<long>(full_blobs.size());
          for (int c = 0; c < kBlobColours; ++c) {
            cv::Mat mask;
            detector.colour_mask(full, static_cast<BlobColour>(c), mask);
            in_windows += cv::countNonZero(mask);
          }
          // The pixels left out are black, noise and all (the noise-free frame: exactly black).
          cv::Mat difference, differ;
          cv::absdiff(full, fast, difference);
          cv::reduce(difference.reshape(1, full.rows * full.cols), differ, 1, cv::REDUCE_MAX);
          black += cv::countNonZero(differ);
          pixels += full.rows * full.cols;
        }
        core::simd::allow_avx2(true);
      }
      EXPECT_GT(blobs, 60) << "trails " << trails;  // the frames show LEDs, and trails
      if (noise == 2) {
        EXPECT_GT(in_windows, 20 * 60) << "trails " << trails;
      }
      // Without trails the floor, white or black, is mostly left out; with them less of it.
      // (The noisier camera's noise can tint the white floor: it is kept.)
      if (noise < 2) {
        EXPECT_GT(static_cast<double>(black), (trails ? 0.05 : 0.3) * static_cast<double>(pixels))
            << "trails " << trails << ", noise " << noise;
      }
    }
  }
}

TEST(BlobFrames, AreTheFullFrameWhereNothingCanBeLeftOut) {
  SwarmScene swarm(true);
  const ViewerPose pose{0.1, -0.2, 0.7};
  // A floor that cannot tell where it is plain (the default reflectance_for_blobs).
  const FunctionFloor plain([](const Eigen::Vector2d&) { return kWhite; });
  OmniCamera camera(shipped_model());
  cv::Mat full, fast;
  camera.render(CameraScene{swarm.boxes, swarm.robots, &plain}, pose, full, 7);
  core::RandomStream noise(7);
  camera.render_for_blobs(CameraScene{swarm.boxes, swarm.robots, &plain}, pose, fast, noise);
  EXPECT_TRUE(identical(full, fast));
  // A blur mixes every pixel into its neighbours: the full frame.
  CameraModel blurred = shipped_model();
  blurred.noise.blur_sigma = 1.0;
  OmniCamera soft(blurred);
  soft.render(swarm.scene(), pose, full, 7);
  core::RandomStream again(7);
  soft.render_for_blobs(swarm.scene(), pose, fast, again);
  EXPECT_TRUE(identical(full, fast));
  // A window that takes black: the full frame.
  CameraModel dark = shipped_model();
  dark.windows[static_cast<int>(BlobColour::kBlue)].value_min = 0;
  dark.windows[static_cast<int>(BlobColour::kBlue)].saturation_min = 0;
  OmniCamera night(dark);
  night.render(swarm.scene(), pose, full, 7);
  core::RandomStream third(7);
  night.render_for_blobs(swarm.scene(), pose, fast, third);
  EXPECT_TRUE(identical(full, fast));
}

TEST(BlobBound, ExcludesOnlyWhatNoNoiseCanBringIntoAWindow) {
  // Random surfaces, frame scales, noise bounds and window floors: whatever the noise within
  // the bound adds to each channel (a grid of offsets to ±bound), an excluded surface's bytes,
  // converted as the renderer converts them, fail BlobDetector's first test.
  core::RandomStream rng(11, "test/blob-bound");
  long excluded = 0, kept = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    BlobBound bound;
    for (float& s : bound.scale) s = static_cast<float>(rng.uniform(150.0, 300.0));
    bound.noise = trial % 3 == 0 ? 0.0f : static_cast<float>(rng.uniform(0.0, 8.0));
    bound.saturation_floor = std::array<int, 4>{0, 28, 60, 99}[trial % 4];
    bound.value_floor = std::array<int, 3>{1, 100, 120}[trial % 3];
    const double grey = rng.uniform(0.0, 1.0);
    const double tint = trial % 2 ? rng.uniform(0.0, 0.15) : rng.uniform(0.0, 1.0);
    const Rgb r{static_cast<float>(grey), static_cast<float>(grey * (1.0 - tint)),
                static_cast<float>(grey * (1.0 - 0.3 * tint))};
    if (!bound.excludes(r)) {
      ++kept;
      continue;
    }
    ++excluded;
    const float level[3] = {r.r * bound.scale[0], r.g * bound.scale[1], r.b * bound.scale[2]};
    constexpr int kSteps = 6;
    for (int i = 0; i <= kSteps; ++i) {
      for (int j = 0; j <= kSteps; ++j) {
        for (int k = 0; k <= kSteps; ++k) {
          const int step[3] = {i, j, k};
          int byte[3];
          for (int c = 0; c < 3; ++c) {
            const float n =
                bound.noise * (2.0f * static_cast<float>(step[c]) / kSteps - 1.0f);
            byte[c] = cv::saturate_cast<std::uint8_t>(level[c] + n);
          }
          const int v = std::max({byte[0], byte[1], byte[2]});
          const int diff = v - std::min({byte[0], byte[1], byte[2]});
          ASSERT_FALSE(v >= bound.value_floor && diff * 255 >= bound.saturation_floor * v)
              << "trial " << trial << ": reflectance " << r.r << " " << r.g << " " << r.b;
        }
      }
    }
  }
  EXPECT_GT(excluded, 2000);
  EXPECT_GT(kept, 2000);
  // The shipped camera at unit gains: the white floor can be left out, a 0.55 grey cannot (its
  // noise alone reaches the pheromone's low saturation), black can; NaN never.
  const CameraModel m = shipped_model();
  BlobBound shipped;
  shipped.scale = {255.0f, 255.0f, 255.0f};
  shipped.noise = 7.0f;  // 3.5 sigma of the shipped pixel noise
  shipped.saturation_floor = m.window(BlobColour::kMagenta).saturation_min - 1;  // the lowest
  shipped.value_floor = m.window(BlobColour::kRed).value_min;                     // the lowest
  EXPECT_TRUE(shipped.excludes(kWhite));
  EXPECT_FALSE(shipped.excludes(Rgb{0.55f * 0.85f, 0.55f * 0.85f, 0.55f * 0.85f}));
  EXPECT_TRUE(shipped.excludes(Rgb{}));
  EXPECT_FALSE(shipped.excludes(Rgb{std::nanf(""), 0.85f, 0.85f}));
  EXPECT_FALSE(shipped.excludes(magenta_coating()));
}

TEST(CameraModelCode, RenderNeedsAFloor) {
  OmniCamera camera(clean_model());
  cv::Mat image;
  EXPECT_THROW(camera.render(CameraScene{}, kViewer, image), std::invalid_argument);
}

}  // namespace
}  // namespace habanero::optics
