// Cost and accuracy of the omnidirectional camera (render + perception) per image sampling.
//
//   bench_camera                 the table: per sampling, µs per frame of rendering (on the
//                                photochromic floor and on a uniform one) and of perception,
//                                and the detection rate and bearing/distance errors of blobs
//   bench_camera --images DIR    also writes one frame of the swarm scene at the shipped
//                                sampling to DIR (polar image and mirror view, PNG)
//
// The swarm scene is what a mission step looks like: the octagon's 20 wall blocks (six lit,
// as in DECISION MAKING), 8 robots, and a photochromic floor carrying the trails 8 random
// walkers laid over the last 60 s (thin trail, 4 cm wide). Accuracy is measured on scenes with a
// single target at a random bearing and distance: a 3 cm pheromone spot (5–30 cm) or a
// 3 × 3 cm lit block (10–30 cm), with the model's default noise. Figures are per frame (one
// robot, one control step), so they compare with the ~25 µs per robot-step budget.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/random.h"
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

// The missions' octagon (reference.md §5): 0.01 × 0.25 × 0.1 m blocks, LEDs at 0.067 m.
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
  for (double t = 0.0; t < duration - 1e-9; t += dt) {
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
    field.expose(doses, t, t + dt);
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
  m.radial_bins = std::max(1, static_cast<int>(std::lround((s.outer_radius - m.inner_radius()) /
                                                           s.radial_step)));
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
    return v.empty() ? 0.0 : s / v.size();
  }
  static double p95(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * v.size()))];
  }
};

double angle_error_deg(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * kPi)) * 180.0 / kPi;
}

// One target per trial; the blob of the target's colour nearest in bearing is scored.
Errors accuracy(const CameraModel& m, bool spots, int trials, std::uint64_t seed) {
  OmniCamera camera(m);
  BlobDetector detector(m);
  core::RandomStream rng(seed, spots ? "bench/spots" : "bench/blocks");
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
    const FunctionFloor floor([&](const Eigen::Vector2d& p) {
      return (p - centre).norm() <= 0.015 ? magenta : Rgb{0.85f, 0.85f, 0.85f};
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
  double render_field_us = 0.0;
  double render_uniform_us = 0.0;
  double perceive_us = 0.0;
  double floor_samples = 0.0;
  double blobs = 0.0;
};

Speed speed(const CameraModel& m, const std::vector<SceneBox>& walls,
            const std::vector<Walker>& walkers, const PhotochromicFloor& field_floor, int frames) {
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
  Speed s;
  double render_field = 0.0, render_uniform = 0.0, perceive = 0.0;
  long samples = 0, found = 0;
  for (int f = 0; f < frames; ++f) {
    for (std::size_t i = 0; i < walkers.size(); ++i) {
      // Turn a little every frame so that consecutive frames do not repeat.
      const ViewerPose pose{walkers[i].x, walkers[i].y, walkers[i].yaw + 0.05 * f};
      auto t0 = Clock::now();
      camera.render(CameraScene{walls, robots, &field_floor}, pose, image, noise);
      auto t1 = Clock::now();
      detector.detect(image, blobs);
      auto t2 = Clock::now();
      camera.render(CameraScene{walls, robots, &uniform}, pose, image, noise);
      auto t3 = Clock::now();
      render_field += std::chrono::duration<double, std::micro>(t1 - t0).count();
      perceive += std::chrono::duration<double, std::micro>(t2 - t1).count();
      render_uniform += std::chrono::duration<double, std::micro>(t3 - t2).count();
      samples += camera.last_floor_samples();
      found += static_cast<long>(blobs.size());
    }
  }
  const double n = static_cast<double>(frames) * walkers.size();
  s.render_field_us = render_field / n;
  s.render_uniform_us = render_uniform / n;
  s.perceive_us = perceive / n;
  s.floor_samples = samples / n;
  s.blobs = found / n;
  return s;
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
  std::string images;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--images") == 0 && i + 1 < argc) {
      images = argv[++i];
    } else {
      std::fprintf(stderr, "usage: bench_camera [--images DIR]\n");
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
  const double now = 60.0;
  const auto walkers = lay_trails(field, rng, now);
  PhotochromicFloor field_floor(field, {});
  field_floor.set_time(now);
  const auto walls = octagon_walls();
  std::fprintf(stderr, "swarm scene: %zu wall blocks, %zu robots, %zu cells touched by UV\n",
               walls.size(), walkers.size(), field.touched_cells());

  const std::vector<Sampling> samplings = {
      {36, 6.0, 112}, {48, 4.0, 112}, {60, 3.0, 112}, {72, 3.0, 112}, {72, 2.0, 112},
      {90, 2.0, 112}, {120, 2.0, 112}, {120, 1.5, 112}, {180, 1.0, 112}, {360, 1.0, 112},
      {72, 3.0, 140}, {90, 2.0, 140}};
  const int frames = 200;
  const int trials = 1000;
  std::printf(
      "%8s %6s %5s %6s | %9s %9s %9s %8s | %5s %6s %6s %6s %6s | %5s %6s %6s %6s %6s\n",
      "bearings", "step", "outer", "pixels", "render_us", "uniform", "perceive", "samples",
      "spot%", "dphi", "dphi95", "dd%", "dd95%", "blk%", "dphi", "dphi95", "dd%", "dd95%");
  for (const Sampling& s : samplings) {
    const CameraModel m = with_sampling(shipped, s);
    const Speed sp = speed(m, walls, walkers, field_floor, frames);
    const Errors spot = accuracy(m, true, trials, 7);
    const Errors block = accuracy(m, false, trials, 7);
    std::printf(
        "%8d %6.1f %5.0f %6d | %9.2f %9.2f %9.2f %8.0f | %5.1f %6.2f %6.2f %6.2f %6.2f | %5.1f "
        "%6.2f %6.2f %6.2f %6.2f\n",
        m.bearings, m.radial_step(), m.outer_radius, m.bearings * m.radial_bins,
        sp.render_field_us, sp.render_uniform_us, sp.perceive_us, sp.floor_samples,
        100.0 * spot.detected / spot.trials, Errors::mean(spot.bearing), Errors::p95(spot.bearing),
        Errors::mean(spot.distance), Errors::p95(spot.distance),
        100.0 * block.detected / block.trials, Errors::mean(block.bearing),
        Errors::p95(block.bearing), Errors::mean(block.distance), Errors::p95(block.distance));
    std::fflush(stdout);
  }
  std::printf("\nshipped sampling (%d bearings x %d radial bins, outer %.0f px):\n",
              shipped.bearings, shipped.radial_bins, shipped.outer_radius);
  std::printf("  false blobs per frame, white floor, default noise: %.4f\n",
              false_blobs(shipped, 5000));
  CameraModel quiet = shipped;
  quiet.noise.enabled = false;
  const Speed q = speed(quiet, walls, walkers, field_floor, frames);
  const Speed n = speed(shipped, walls, walkers, field_floor, frames);
  std::printf("  render us: %.2f noise-free, %.2f with noise; perception us: %.2f; blobs/frame %.2f\n",
              q.render_field_us, n.render_field_us, n.perceive_us, n.blobs);

  if (!images.empty()) {
    std::filesystem::create_directories(images);
    OmniCamera camera(shipped);
    std::vector<SceneCylinder> robots;
    for (const auto& w : walkers) robots.push_back({w.x, w.y, 0.035, 0.0, 0.13, {0.4f, 0.4f, 0.4f}});
    core::RandomStream noise(1, "bench/image");
    cv::Mat polar, mirror, bgr;
    const ViewerPose pose{walkers[0].x, walkers[0].y, walkers[0].yaw};
    camera.render(CameraScene{walls, robots, &field_floor}, pose, polar, noise);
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
    fine_camera.render(CameraScene{walls, robots, &field_floor}, pose, polar, noise);
    MirrorImageMapper(fine).to_mirror(polar, mirror);
    cv::cvtColor(mirror, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite((std::filesystem::path(images) / "camera_mirror_fine.png").string(), bgr);
    std::fprintf(stderr, "wrote %s/camera_{polar,mirror,mirror_fine}.png\n", images.c_str());
  }
  return 0;
}
