// Cost and accuracy of the omnidirectional camera (render + perception) per image sampling.
//
//   bench_camera                 the table: per sampling, µs per frame of rendering (with the
//                                floor read directly from the photochromic field, from its dense
//                                mirror, and a uniform floor: the camera's own cost) and of
//                                perception, and the detection rate and bearing/distance errors
//                                of blobs; then the shipped sampling's false-blob rate
//   bench_camera --profile       only the shipped sampling's swarm frames, longer (profilers)
//   bench_camera --images DIR    also writes one frame of the swarm scene at the shipped
//                                sampling to DIR (polar image, mirror view, and the mirror view
//                                at the real sensor's sampling; PNG)
//
// The swarm scene is what a mission step looks like: the octagon's 20 wall blocks (six lit,
// as in DECISION MAKING), 8 robots, and a photochromic floor carrying the trails 8 random
// walkers laid over the last 60 s (thin trail, 4 cm wide). Accuracy is measured on scenes with a
// single target at a random bearing and distance, with the model's default noise: 3 cm and
// 4 cm pheromone spots and a 4 × 12 cm trail piece (5–30 cm), a 3 × 3 cm lit block (10–30 cm).
// Figures are per frame (one robot, one control step), to compare with the ~25 µs per
// robot-step budget; timings are the best of 5 rounds because the machine is shared.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "bench/start.h"
#include "core/allocator.h"
#include "core/model.h"
#include "core/random.h"
#include "optics/camera_floor.h"
#include "optics/camera_mirror.h"
#include "optics/camera_model.h"
#include "optics/camera_render.h"
#include "optics/camera_scene.h"
#include "optics/perception_blobs.h"
#include "photochromic/field.h"
#include "photochromic/material.h"

namespace {

using namespace habanero;
using namespace habanero::optics;
using Clock = std::chrono::steady_clock;

constexpr double kPi = std::numbers::pi;
const std::filesystem::path kModels = HABANERO_MODELS_DIR;

// The missions' octagon (docs/original.md §5): 0.01 × 0.25 × 0.1 m blocks, LEDs at 0.067 m.
std::vector<SceneBox> octagon_walls() {
  std::vector<SceneBox> boxes;
  auto add = [&](double x, double y, double yaw) {
    SceneBox b;
    b.x = x;
    b.y = y;
    b.z = 0.05;
    b.yaw = yaw;
    b.size_x = 0.01;
    b.size_y = 0.25;
    b.size_z = 0.1;
    boxes.push_back(b);
  };
  for (double y : {-0.5, -0.25, 0.0, 0.25, 0.5}) {
    add(0.565, y, 0.0);
    add(-0.565, y, 0.0);
  }
  for (double x : {-0.25, 0.0, 0.25}) {
    add(x, 0.81, kPi / 2);
    add(x, -0.81, kPi / 2);
  }
  add(0.47, 0.7175, kPi / 4);
  add(0.47, -0.7175, -kPi / 4);
  add(-0.47, 0.7175, -kPi / 4);
  add(-0.47, -0.7175, kPi / 4);
  // DECISION MAKING: green bottom-left, blue top-right (three blocks each).
  for (auto& b : boxes) {
    if (b.x < -0.4 && b.y < -0.2) {
      b.has_leds = true;
      b.led = led_emission(BlobColour::kGreen);
    }
    if (b.x > 0.4 && b.y > 0.2) {
      b.has_leds = true;
      b.led = led_emission(BlobColour::kBlue);
    }
  }
  return boxes;
}

struct Walker {
  double x, y, yaw;
};

// Eight random walkers inside the octagon, 60 s at 0.1 m/s, each laying a 4 cm trail (cells
// within 2 cm of its centre at 20 W/m², as the original's thin trail and phormica.xml's
// arithmetic assume). Returns their final poses.
std::vector<Walker> lay_trails(photochromic::PhotochromicField& field, core::RandomStream& rng,
                               double duration) {
  std::vector<Walker> w;
  while (w.size() < 8) {
    Walker c{rng.uniform(-0.42, 0.42), rng.uniform(-0.65, 0.65), rng.uniform(-kPi, kPi)};
    bool free = true;
    for (const auto& o : w) free = free && std::hypot(o.x - c.x, o.y - c.y) > 0.09;
    if (free) w.push_back(c);
  }
  const double dt = 0.1;
  std::vector<photochromic::CellDose> doses;
  const int reach = static_cast<int>(std::ceil(0.02 / field.cell_size()));
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int step = 0; step < steps; ++step) {
    const double t = step * dt;
    doses.clear();
    for (auto& r : w) {
      r.yaw += rng.uniform(-0.3, 0.3);
      double nx = r.x + 0.01 * std::cos(r.yaw);
      double ny = r.y + 0.01 * std::sin(r.yaw);
      if (std::abs(nx) > 0.45 || std::abs(ny) > 0.68) {
        r.yaw += kPi;  // bounce off the walls
      } else {
        r.x = nx;
        r.y = ny;
      }
      const auto centre = field.cell_at({r.x, r.y});
      if (!centre) continue;
      for (int dx = -reach; dx <= reach; ++dx) {
        for (int dy = -reach; dy <= reach; ++dy) {
          const photochromic::CellIndex cell{centre->ix + dx, centre->iy + dy};
          if (!field.contains(cell)) continue;
          if ((field.cell_centre(cell) - Eigen::Vector2d(r.x, r.y)).norm() > 0.02) continue;
          doses.push_back({cell, 20.0 * dt});
        }
      }
    }
    field.expose(doses, t, (step + 1) * dt);
  }
  return w;
}

struct Sampling {
  int bearings;
  double radial_step;   // real-image pixels
  double outer_radius;  // real-image pixels
};

CameraModel with_sampling(CameraModel m, const Sampling& s) {
  m.bearings = s.bearings;
  m.outer_radius = s.outer_radius;
  m.radial_bins = std::max(
      1, static_cast<int>(std::lround((s.outer_radius - m.inner_radius()) / s.radial_step)));
  return m;
}

struct Errors {
  int trials = 0;
  int detected = 0;
  std::vector<double> bearing;   // degrees
  std::vector<double> distance;  // relative, %
  int extra = 0;                 // blobs besides the target's
  static double mean(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }
  static double p95(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(v.size())))];
  }
};

double angle_error_deg(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * kPi)) * 180.0 / kPi;
}

enum class Target { kSpot, kWideSpot, kTrail, kBlock };

// One target per trial; the blob of the target's colour nearest in bearing is scored.
Errors accuracy(const CameraModel& m, Target target, int trials, std::uint64_t seed) {
  OmniCamera camera(m);
  BlobDetector detector(m);
  const bool spots = target != Target::kBlock;
  core::RandomStream rng(seed, target == Target::kSpot       ? "bench/spots"
                               : target == Target::kWideSpot ? "bench/wide-spots"
                               : target == Target::kTrail    ? "bench/trails"
                                                             : "bench/blocks");
  core::RandomStream noise(seed, "bench/noise");
  Errors e;
  cv::Mat image;
  std::vector<Blob> blobs;
  const ViewerPose viewer{0.0, 0.0, 0.0};
  const BlobColour colours[] = {BlobColour::kGreen, BlobColour::kBlue, BlobColour::kRed};
  for (int k = 0; k < trials; ++k) {
    const double bearing = rng.uniform(-kPi, kPi);
    double distance = 0.0;
    BlobColour colour = BlobColour::kMagenta;
    Eigen::Vector2d centre;
    std::vector<SceneBox> boxes;
    if (spots) {
      distance = rng.uniform(0.05, 0.30);
      centre = {distance * std::cos(bearing), distance * std::sin(bearing)};
    } else {
      const double d_centre = rng.uniform(0.10, 0.30);
      distance = d_centre - 0.015;  // the face turned to the camera
      colour = colours[k % 3];
      SceneBox b;
      b.x = d_centre * std::cos(bearing);
      b.y = d_centre * std::sin(bearing);
      b.z = 0.05;
      b.yaw = bearing + rng.uniform(-0.3, 0.3);
      b.size_x = b.size_y = 0.03;
      b.size_z = 0.1;
      b.has_leds = true;
      b.led = led_emission(colour);
      boxes.push_back(b);
      centre = {1e3, 1e3};  // no spot
    }
    const Rgb magenta{0.590f, 0.107f, 0.515f};  // phormica coating at x = 0.9
    // A trail piece: 4 cm wide (the original's thin trail), 12 cm long, any direction.
    const double heading = rng.uniform(0.0, kPi);
    const Eigen::Vector2d along(std::cos(heading), std::sin(heading));
    const bool trail = target == Target::kTrail;
    const FunctionFloor floor([&](const Eigen::Vector2d& p) {
      const Eigen::Vector2d q = p - centre;
      const double u = q.dot(along);
      const double radius = target == Target::kWideSpot ? 0.02 : 0.015;
      const bool in =
          trail ? std::abs(u) <= 0.06 && (q - u * along).norm() <= 0.02 : q.norm() <= radius;
      return in ? magenta : Rgb{0.85f, 0.85f, 0.85f};
    });
    camera.render(CameraScene{boxes, {}, &floor}, viewer, image, noise);
    detector.detect(image, blobs);
    ++e.trials;
    const Blob* best = nullptr;
    for (const Blob& b : blobs) {
      if (b.colour != colour) {
        ++e.extra;
        continue;
      }
      if (best == nullptr ||
          angle_error_deg(b.angle, bearing) < angle_error_deg(best->angle, bearing)) {
        if (best != nullptr) ++e.extra;
        best = &b;
      } else {
        ++e.extra;
      }
    }
    if (best == nullptr) continue;
    ++e.detected;
    e.bearing.push_back(angle_error_deg(best->angle, bearing));
    e.distance.push_back(100.0 * std::abs(best->distance - distance) / distance);
  }
  return e;
}

struct Speed {
  double render_direct_us = 0.0;    // floor read from the field at every pixel
  double render_mirrored_us = 0.0;  // floor read from the dense mirror
  double render_uniform_us = 0.0;   // a constant floor: the camera's own cost
  double perceive_us = 0.0;
  double floor_samples = 0.0;
  double blobs = 0.0;
};

// Per-frame costs on the swarm scene: each of the 8 robots renders and perceives, turning a
// little every frame. The machine is shared: each figure is the best of 5 rounds.
Speed speed(const CameraModel& m, const std::vector<SceneBox>& walls,
            const std::vector<Walker>& walkers, const PhotochromicFloor& direct,
            const MirroredPhotochromicFloor& mirrored, int frames) {
  OmniCamera camera(m);
  BlobDetector detector(m);
  core::RandomStream noise(1, "bench/speed");
  std::vector<SceneCylinder> robots;
  for (const auto& w : walkers) {
    SceneCylinder c;
    c.x = w.x;
    c.y = w.y;
    c.radius = 0.035;
    c.top = 0.13;
    robots.push_back(c);
  }
  const FunctionFloor uniform([](const Eigen::Vector2d&) { return Rgb{0.85f, 0.85f, 0.85f}; });
  cv::Mat image;
  std::vector<Blob> blobs;
  Speed best;
  best.render_direct_us = best.render_mirrored_us = best.render_uniform_us = best.perceive_us =
      1e30;
  auto us = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::micro>(b - a).count();
  };
  for (int round = 0; round < 5; ++round) {
    double t_direct = 0.0, t_mirrored = 0.0, t_uniform = 0.0, t_perceive = 0.0;
    long samples = 0, found = 0;
    for (int f = 0; f < frames; ++f) {
      for (std::size_t i = 0; i < walkers.size(); ++i) {
        const ViewerPose pose{walkers[i].x, walkers[i].y, walkers[i].yaw + 0.05 * f};
        const auto t0 = Clock::now();
        camera.render(CameraScene{walls, robots, &direct}, pose, image, noise);
        const auto t1 = Clock::now();
        camera.render(CameraScene{walls, robots, &uniform}, pose, image, noise);
        const auto t2 = Clock::now();
        camera.render(CameraScene{walls, robots, &mirrored}, pose, image, noise);
        const auto t3 = Clock::now();
        detector.detect(image, blobs);
        const auto t4 = Clock::now();
        t_direct += us(t0, t1);
        t_uniform += us(t1, t2);
        t_mirrored += us(t2, t3);
        t_perceive += us(t3, t4);
        samples += camera.last_floor_samples();
        found += static_cast<long>(blobs.size());
      }
    }
    const double n = static_cast<double>(frames) * static_cast<double>(walkers.size());
    best.render_direct_us = std::min(best.render_direct_us, t_direct / n);
    best.render_mirrored_us = std::min(best.render_mirrored_us, t_mirrored / n);
    best.render_uniform_us = std::min(best.render_uniform_us, t_uniform / n);
    best.perceive_us = std::min(best.perceive_us, t_perceive / n);
    best.floor_samples = static_cast<double>(samples) / n;
    best.blobs = static_cast<double>(found) / n;
  }
  return best;
}

// False blobs per frame on an empty white floor with the model's noise.
double false_blobs(const CameraModel& m, int frames) {
  OmniCamera camera(m);
  BlobDetector detector(m);
  core::RandomStream noise(3, "bench/false");
  const FunctionFloor white([](const Eigen::Vector2d&) { return Rgb{0.85f, 0.85f, 0.85f}; });
  cv::Mat image;
  std::vector<Blob> blobs;
  long count = 0;
  for (int f = 0; f < frames; ++f) {
    camera.render(CameraScene{{}, {}, &white}, {0.0, 0.0, 0.01 * f}, image, noise);
    detector.detect(image, blobs);
    count += static_cast<long>(blobs.size());
  }
  return static_cast<double>(count) / frames;
}

}  // namespace

int main(int argc, char** argv) {
  if (!habanero::benchmark::environment_ok("bench_camera")) return 2;
  habanero::core::keep_freed_memory();  // as the habanero program does (core/allocator.h)
  std::string images;
  bool profile = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--images") == 0 && i + 1 < argc) {
      images = argv[++i];
    } else if (std::strcmp(argv[i], "--profile") == 0) {
      profile = true;
    } else {
      std::fprintf(stderr, "usage: bench_camera [--images DIR] [--profile]\n");
      return 2;
    }
  }
  // OpenCV's own worker threads cost more than they save on images this small, and the
  // simulator parallelises across simulations: measure single-threaded, as it will run.
  cv::setNumThreads(1);

  const CameraModel shipped =
      load_camera_model(core::ModelDocument::load_file(kModels / "optics/camera.xml"));
  const auto material = photochromic::load_photochromic_material(
      core::ModelDocument::load_file(kModels / "floor/phormica.xml"));
  photochromic::PhotochromicField field(material, -0.6, 0.6, -0.85, 0.85, 0.005);
  core::RandomStream rng(2024, "bench/walkers");
  const double now = 600 * 0.1;  // the end of the walkers' last 0.1 s step, exactly
  const auto walkers = lay_trails(field, rng, now);
  PhotochromicFloor field_floor(field, {});
  field_floor.set_time(now);
  const MirroredPhotochromicFloor mirrored_floor(field, {}, now);
  const auto walls = octagon_walls();
  std::fprintf(stderr, "swarm scene: %zu wall blocks, %zu robots, %zu cells touched by UV\n",
               walls.size(), walkers.size(), field.touched_cells());

  if (!images.empty()) {
    std::filesystem::create_directories(images);
    OmniCamera camera(shipped);
    std::vector<SceneCylinder> robots;
    for (const auto& w : walkers)
      robots.push_back({w.x, w.y, 0.035, 0.0, 0.13, {0.4f, 0.4f, 0.4f}});
    core::RandomStream noise(1, "bench/image");
    cv::Mat polar, mirror, bgr;
    const ViewerPose pose{walkers[0].x, walkers[0].y, walkers[0].yaw};
    camera.render(CameraScene{walls, robots, &mirrored_floor}, pose, polar, noise);
    MirrorImageMapper(shipped).to_mirror(polar, mirror);
    cv::cvtColor(polar, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite((std::filesystem::path(images) / "camera_polar.png").string(), bgr);
    cv::cvtColor(mirror, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite((std::filesystem::path(images) / "camera_mirror.png").string(), bgr);
    // The same view at the real sensor's sampling, for comparison.
    CameraModel fine = shipped;
    fine.bearings = 360;
    fine.radial_bins = static_cast<int>(std::lround(fine.outer_radius - fine.inner_radius()));
    OmniCamera fine_camera(fine);
    fine_camera.render(CameraScene{walls, robots, &mirrored_floor}, pose, polar, noise);
    MirrorImageMapper(fine).to_mirror(polar, mirror);
    cv::cvtColor(mirror, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite((std::filesystem::path(images) / "camera_mirror_fine.png").string(), bgr);
    std::fprintf(stderr, "wrote %s/camera_{polar,mirror,mirror_fine}.png\n", images.c_str());
  }
  if (profile) {  // the shipped sampling's swarm frames only, for profilers
    const Speed sp = speed(shipped, walls, walkers, field_floor, mirrored_floor, 1000);
    std::printf("direct %.2f mirrored %.2f uniform %.2f perceive %.2f us\n", sp.render_direct_us,
                sp.render_mirrored_us, sp.render_uniform_us, sp.perceive_us);
    return 0;
  }
  const std::vector<Sampling> samplings = {
      {36, 6.0, 112},  {48, 4.0, 112},  {48, 3.0, 112}, {60, 3.0, 112}, {60, 2.5, 112},
      {72, 3.0, 112},  {72, 2.5, 112},  {72, 2.0, 112}, {90, 2.0, 112}, {120, 2.0, 112},
      {180, 1.0, 112}, {360, 1.0, 112}, {72, 3.0, 140}, {72, 2.5, 140}};
  const int frames = 50;
  const int trials = 1000;
  std::printf(
      "per frame (one robot, one control step); render = noisy frame; floor: direct field"
      " reads / dense mirror / uniform;\n");
  std::printf(
      "targets, 1000 each at random bearing, with noise: 3 cm spot at 5-30 cm (and the"
      " detection rate of 4 cm spots), 4 x 12 cm trail piece at 5-30 cm, 3 x 3 cm lit"
      " block at 10-30 cm;\n");
  std::printf(
      "det%% = detected, dphi = mean |bearing error| deg, p95 = 95th percentile, dd%% ="
      " mean |distance error| %%\n\n");
  std::printf(
      "%4s %5s %5s %5s | %7s %7s %7s %7s %6s | %5s %5s %5s %5s | %5s | %5s %5s %5s %5s | %5s "
      "%5s %5s %5s\n",
      "rows", "step", "outer", "px", "direct", "mirror", "unif", "percv", "floor", "spot%", "dphi",
      "p95", "dd%", "4cm%", "trl%", "dphi", "p95", "dd%", "blk%", "dphi", "p95", "dd%");
  for (const Sampling& s : samplings) {
    const CameraModel m = with_sampling(shipped, s);
    const Speed sp = speed(m, walls, walkers, field_floor, mirrored_floor, frames);
    const Errors spot = accuracy(m, Target::kSpot, trials, 7);
    const Errors wide = accuracy(m, Target::kWideSpot, trials, 7);
    const Errors trail = accuracy(m, Target::kTrail, trials, 7);
    const Errors block = accuracy(m, Target::kBlock, trials, 7);
    auto cells = [](const Errors& e) {
      std::printf(" | %5.1f %5.2f %5.2f %5.2f", 100.0 * e.detected / e.trials,
                  Errors::mean(e.bearing), Errors::p95(e.bearing), Errors::mean(e.distance));
    };
    std::printf("%4d %5.1f %5.0f %5d | %7.2f %7.2f %7.2f %7.2f %6.0f", m.bearings, m.radial_step(),
                m.outer_radius, m.bearings * m.radial_bins, sp.render_direct_us,
                sp.render_mirrored_us, sp.render_uniform_us, sp.perceive_us, sp.floor_samples);
    cells(spot);
    std::printf(" | %5.1f", 100.0 * wide.detected / wide.trials);
    cells(trail);
    cells(block);
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf("\nshipped sampling (%d bearings x %d radial bins of %.2f px, outer %.0f px):\n",
              shipped.bearings, shipped.radial_bins, shipped.radial_step(), shipped.outer_radius);
  std::printf("  false blobs per frame, empty white floor, default noise: %.4f\n",
              false_blobs(shipped, 5000));
  CameraModel quiet = shipped;
  quiet.noise.enabled = false;
  const Speed q = speed(quiet, walls, walkers, field_floor, mirrored_floor, frames);
  const Speed n = speed(shipped, walls, walkers, field_floor, mirrored_floor, frames);
  std::printf(
      "  render us (mirrored floor): %.2f noise-free, %.2f with noise; perception us %.2f;"
      " blobs per frame %.2f\n",
      q.render_mirrored_us, n.render_mirrored_us, n.perceive_us, n.blobs);
  std::printf(
      "  camera total (noisy render on the mirrored floor + perception): %.2f us per "
      "robot-step\n",
      n.render_mirrored_us + n.perceive_us);

  return 0;
}
