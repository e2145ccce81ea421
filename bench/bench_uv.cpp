// Cost of the UV footprint and swept dose (optics/uv_footprint.h, optics/uv_dose.h).
//
//   bench_uv            kernels and sweeps at 2, 2.5 and 3 mm cells, the shipped module
//   bench_uv CELL       one cell size (metres), e.g. bench_uv 0.0025
//
// Per-unit figures: kernel size in cells, milliseconds per trace, microseconds per sweep (one
// robot, one 20 ms physics sub-step) for three motions of the e-puck at its 0.12 m/s limit, and
// for comparison what the floor field then spends on that sweep's doses (expose).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "bench/start.h"
#include "core/allocator.h"
#include "core/model.h"
#include "core/random.h"
#include "optics/uv_dose.h"
#include "optics/uv_footprint.h"
#include "optics/uv_module.h"
#include "photochromic/field.h"
#include "photochromic/material.h"

namespace {

using namespace habanero;
using Clock = std::chrono::steady_clock;

const std::filesystem::path kModels = HABANERO_MODELS_DIR;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The e-puck's body and wheels from models/epuck.xml; tyre width 5 mm (docs/sources.md §2: the
// robot model has none).
optics::RobotOccluder epuck_occluder() {
  const auto doc = core::ModelDocument::load_file(kModels / "epuck.xml");
  const auto* body = doc.root()->FirstChildElement("body");
  const auto* wheels = doc.root()->FirstChildElement("wheels");
  optics::RobotOccluder r;
  r.body_radius = body->DoubleAttribute("radius");
  r.body_bottom = body->DoubleAttribute("clearance");
  r.body_top = r.body_bottom + body->DoubleAttribute("height");
  r.wheel_radius = wheels->DoubleAttribute("radius");
  r.wheel_separation = wheels->DoubleAttribute("separation");
  r.wheel_width = 0.005;
  return r;
}

// Wheel speeds (m/s) of a motion: straight, a random walk's arcs and turns, spinning in place.
struct Motion {
  const char* name;
  double left, right;
  bool random_turns;
};

struct SweepCost {
  double us_per_sweep = 0.0;
  double doses_per_sweep = 0.0;
  double samples_per_sweep = 0.0;
  double us_expose_per_sweep = 0.0;
};

SweepCost run(const optics::UvKernel& kernel, const Motion& motion, double cell,
              const photochromic::PhotochromicMaterial& material) {
  constexpr double kDt = 0.02;  // models/physics.xml sub-step
  constexpr int kSweeps = 20000;
  constexpr double kHalf = 0.9;  // arena half-size, m
  const double axle = epuck_occluder().wheel_separation;
  photochromic::PhotochromicField field(material, -kHalf - 0.1, kHalf + 0.1, -kHalf - 0.1,
                                        kHalf + 0.1, cell);
  const optics::FloorGrid grid = optics::FloorGrid::of(field);
  optics::UvDoseSweep sweep;
  std::vector<photochromic::CellDose> doses;
  core::RandomStream random(1, "bench/uv");
  optics::PlanarPose pose{0.0, 0.0, 0.3};
  double left = motion.left, right = motion.right;
  double sweep_s = 0.0, expose_s = 0.0, count = 0.0, samples = 0.0;
  for (int k = 0; k < kSweeps; ++k) {
    if (motion.random_turns && k % 5 == 0) {
      // A new wheel command every 100 ms control step: mostly forward arcs, sometimes a turn.
      const double turn = random.uniform(-1.0, 1.0);
      left = 0.12 * std::min(1.0, 1.0 + turn);
      right = 0.12 * std::min(1.0, 1.0 - turn);
    }
    // Differential drive over the sub-step.
    const double v = 0.5 * (left + right), w = (right - left) / axle;
    optics::PlanarPose next{pose.x + v * kDt * std::cos(pose.yaw + 0.5 * w * kDt),
                            pose.y + v * kDt * std::sin(pose.yaw + 0.5 * w * kDt),
                            pose.yaw + w * kDt};
    if (std::abs(next.x) > kHalf || std::abs(next.y) > kHalf) {
      next = {0.0, 0.0, next.yaw};  // back to the centre, outside the timed sweep
      pose = next;
    }
    doses.clear();
    const auto t0 = Clock::now();
    sweep.sweep(kernel, pose, next, kDt, grid, doses);
    sweep_s += seconds_since(t0);
    const auto t1 = Clock::now();
    field.expose(doses, k * kDt, (k + 1) * kDt);
    expose_s += seconds_since(t1);
    count += static_cast<double>(doses.size());
    samples += sweep.last_samples();
    pose = next;
  }
  return {sweep_s / kSweeps * 1e6, count / kSweeps, samples / kSweeps, expose_s / kSweeps * 1e6};
}

void bench(double cell) {
  const auto model = optics::load_uv_module_model(
      core::ModelDocument::load_file(kModels / "optics" / "uv-ring.xml"));
  const auto material = photochromic::load_photochromic_material(
      core::ModelDocument::load_file(kModels / "floor" / "phormica.xml"));
  const auto t0 = Clock::now();
  optics::UvFootprint footprint(model, epuck_occluder(), cell);
  const double construct_ms = seconds_since(t0) * 1e3;
  // Re-tracing for a tilt (one bin), and the per-step cost of asking the cache.
  const auto t1 = Clock::now();
  footprint.kernel(optics::UvMode::kThick, 1.0 * std::numbers::pi / 180.0,
                   0.5 * std::numbers::pi / 180.0);
  const double retrace_ms = seconds_since(t1) * 1e3;
  const auto t2 = Clock::now();
  constexpr int kLookups = 100000;
  std::size_t sink = 0;
  for (int k = 0; k < kLookups; ++k) {
    sink += footprint
                .kernel(optics::UvMode::kThick, (1.0 + 1e-6 * k) * std::numbers::pi / 180.0,
                        0.5 * std::numbers::pi / 180.0)
                ->size();
  }
  const double lookup_ns = seconds_since(t2) / kLookups * 1e9;
  std::printf(
      "cell %.1f mm: both level kernels traced in %.1f ms; one tilted thick kernel "
      "%.1f ms; cached lookup %.0f ns (%zu)\n",
      cell * 1e3, construct_ms, retrace_ms, lookup_ns, sink % 7);

  const Motion motions[] = {{"straight 0.12 m/s", 0.12, 0.12, false},
                            {"random arcs", 0.12, 0.12, true},
                            {"spin in place", -0.12, 0.12, false}};
  for (optics::UvMode mode : {optics::UvMode::kThin, optics::UvMode::kThick}) {
    const optics::UvKernel& kernel = footprint.level(mode);
    std::printf("  %-5s kernel %5zu cells (peak %.1f W/m^2, %.1f%% of the power on the floor)\n",
                mode == optics::UvMode::kThin ? "thin" : "thick", kernel.size(),
                kernel.peak_irradiance(),
                100.0 * kernel.floor_power() / (mode == optics::UvMode::kThin ? 3.0 : 9.0) /
                    model.radiant_power(*model.led(1)));
    for (const Motion& motion : motions) {
      const SweepCost c = run(kernel, motion, cell, material);
      std::printf(
          "    %-18s %6.2f us per sweep per robot, %5.0f doses, %4.1f samples; field "
          "expose of them %6.1f us\n",
          motion.name, c.us_per_sweep, c.doses_per_sweep, c.samples_per_sweep,
          c.us_expose_per_sweep);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (!habanero::benchmark::environment_ok("bench_uv")) return 2;
  habanero::core::keep_freed_memory();  // as the habanero program does (core/allocator.h)
  if (argc > 1) {
    const auto cell = core::parse_number(argv[1]);
    if (!cell || !(*cell > 0.0005) || !(*cell < 0.05)) {
      std::fprintf(stderr, "bench_uv: cell size %s: must be a number of metres in (0.0005, 0.05)\n",
                   argv[1]);
      return 2;
    }
    bench(*cell);
    return 0;
  }
  for (double cell : {0.002, 0.0025, 0.003}) bench(cell);
  return 0;
}
