#include "core/format.h"
#include "core/simd.h"
#include "optics/uv_dose.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace habanero::optics {

namespace {

bool finite(const PlanarPose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

// Kernel arrays are padded to a multiple of this many cells (zero dose), so the position pass
// runs in whole blocks that the compiler turns into vector instructions even at -O2.
constexpr std::size_t kLanes = UvKernel::kSimdBlock;

// The position pass of the sweep for one sample: where each kernel cell's centre lands (cell
// units of the scratch box, >= 0 so truncation is floor) and its dose's bilinear shares. A free
// function over restrict pointers, in fixed blocks, so that it vectorises.
[[gnu::always_inline]] inline void place_cells_body(const float* __restrict kx, const float* __restrict ky, const float* __restrict ke,
                 std::size_t m, float u0, float v0, float cs, float sn, float dose_weight,
                 std::int32_t width, std::int32_t* __restrict target, float* __restrict w00,
                 float* __restrict w10, float* __restrict w01, float* __restrict w11) {
  for (std::size_t block = 0; block < m; block += kLanes) {
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      const std::size_t q = block + lane;
      const float u = u0 + cs * kx[q] - sn * ky[q];
      const float v = v0 + sn * kx[q] + cs * ky[q];
      const std::int32_t iu = static_cast<std::int32_t>(u);
      const std::int32_t iv = static_cast<std::int32_t>(v);
      const float fu = u - static_cast<float>(iu);
      const float fv = v - static_cast<float>(iv);
      const float dose = dose_weight * ke[q];
      const float low = dose - dose * fv;
      const float high = dose * fv;
      target[q] = iv * width + iu;
      w00[q] = low - low * fu;
      w10[q] = low * fu;
      w01[q] = high - high * fu;
      w11[q] = high * fu;
    }
  }
}

// The same loop compiled twice: for the x86-64 baseline (SSE2, 4 lanes, in place_cells below)
// and with AVX2 (8 lanes), chosen at run time (core/simd.h). The operations are the same per
// lane (float products and sums, truncation, integer products; no fused multiply-add), so both
// give the same bits.
#if defined(__x86_64__)
__attribute__((target("avx2"))) void place_cells_avx2(
    const float* __restrict kx, const float* __restrict ky, const float* __restrict ke,
    std::size_t m, float u0, float v0, float cs, float sn, float dose_weight, std::int32_t width,
    std::int32_t* __restrict target, float* __restrict w00, float* __restrict w10,
    float* __restrict w01, float* __restrict w11) {
  place_cells_body(kx, ky, ke, m, u0, v0, cs, sn, dose_weight, width, target, w00, w10, w01, w11);
}
#endif

void place_cells(const float* __restrict kx, const float* __restrict ky, const float* __restrict ke,
                 std::size_t m, float u0, float v0, float cs, float sn, float dose_weight,
                 std::int32_t width, std::int32_t* __restrict target, float* __restrict w00,
                 float* __restrict w10, float* __restrict w01, float* __restrict w11) {
#if defined(__x86_64__)
  if (core::simd::avx2()) {
    place_cells_avx2(kx, ky, ke, m, u0, v0, cs, sn, dose_weight, width, target, w00, w10, w01, w11);
    return;
  }
#endif
  place_cells_body(kx, ky, ke, m, u0, v0, cs, sn, dose_weight, width, target, w00, w10, w01, w11);
}

}  // namespace

FloorGrid FloorGrid::of(const photochromic::PhotochromicField& field) {
  const double c = field.cell_size();
  const Eigen::Vector2d first = field.cell_centre({0, 0});
  return {first.x() - 0.5 * c, first.y() - 0.5 * c, c, field.columns(), field.rows()};
}

void UvDoseSweep::sweep(const UvKernel& kernel, const PlanarPose& start, const PlanarPose& end,
                        double dt, const FloorGrid& grid,
                        std::vector<photochromic::CellDose>& doses) {
  last_samples_ = 0;
  const double c = grid.cell_size;
  if (!(std::abs(kernel.cell_size() - c) <= 1e-9 * c)) {
    throw std::invalid_argument("UV dose: kernel cell size " + core::format_number(kernel.cell_size()) +
                                " m differs from the floor's " + core::format_number(c) + " m");
  }
  if (!finite(start) || !finite(end) || !(dt >= 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("UV dose: poses (" + core::format_number(start.x) + ", " + core::format_number(start.y) +
                                ", " + core::format_number(start.yaw) + ") -> (" + core::format_number(end.x) + ", " +
                                core::format_number(end.y) + ", " + core::format_number(end.yaw) + ") over " + core::format_number(dt) +
                                " s: need finite poses and dt >= 0");
  }
  if (kernel.empty() || dt == 0.0 || grid.columns <= 0 || grid.rows <= 0) return;

  const double dx = end.x - start.x;
  const double dy = end.y - start.y;
  const double dyaw = std::remainder(end.yaw - start.yaw, 2.0 * std::numbers::pi);
  // No kernel cell may move more than half a floor cell between samples: translation plus the
  // arc its farthest cell describes.
  const double travel = (std::hypot(dx, dy) + std::abs(dyaw) * kernel.reach()) / c;
  const double wanted = std::ceil(2.0 * travel);
  // A million samples is a path of kilometres: a broken pose, not a robot.
  if (!(wanted <= 1e6)) {
    throw std::invalid_argument("UV dose: a sweep of " + core::format_number(travel) +
                                " cells in one sub-step: the pose jumped");
  }
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(wanted));
  last_samples_ = static_cast<int>(n);

  samples_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
    const double yaw = start.yaw + t * dyaw;
    samples_[k] = {(start.x + t * dx - grid.x_min) / c - 0.5,
                   (start.y + t * dy - grid.y_min) / c - 0.5, std::cos(yaw), std::sin(yaw)};
  }
  // A long path (a robot crossing many kernel lengths in one sub-step) goes through the scratch
  // grid in pieces of about one kernel length, so its size stays that of a normal sweep.
  const double extent = std::max(kernel.max_centre_x() - kernel.min_centre_x(),
                                 kernel.max_centre_y() - kernel.min_centre_y());
  const std::size_t piece = std::max<std::size_t>(16, static_cast<std::size_t>(2.0 * extent));
  const double weight = dt / static_cast<double>(n);
  for (std::size_t first = 0; first < n; first += piece) {
    deposit(kernel, first, std::min(n, first + piece), weight, grid, doses);
  }
}

void UvDoseSweep::deposit(const UvKernel& kernel, std::size_t first, std::size_t last,
                          double weight, const FloorGrid& grid,
                          std::vector<photochromic::CellDose>& doses) {
  // Box of the kernel's cell centres at every sample: the kernel's own box, rotated.
  const double mid_x = 0.5 * (kernel.min_centre_x() + kernel.max_centre_x());
  const double mid_y = 0.5 * (kernel.min_centre_y() + kernel.max_centre_y());
  const double half_x = 0.5 * (kernel.max_centre_x() - kernel.min_centre_x());
  const double half_y = 0.5 * (kernel.max_centre_y() - kernel.min_centre_y());
  double lo_u = std::numeric_limits<double>::infinity();
  double lo_v = lo_u;
  double hi_u = -lo_u;
  double hi_v = -lo_u;
  for (std::size_t k = first; k < last; ++k) {
    const Sample& s = samples_[k];
    const double cu = s.u + s.cos_yaw * mid_x - s.sin_yaw * mid_y;
    const double cv = s.v + s.sin_yaw * mid_x + s.cos_yaw * mid_y;
    const double ru = std::abs(s.cos_yaw) * half_x + std::abs(s.sin_yaw) * half_y;
    const double rv = std::abs(s.sin_yaw) * half_x + std::abs(s.cos_yaw) * half_y;
    lo_u = std::min(lo_u, cu - ru);
    hi_u = std::max(hi_u, cu + ru);
    lo_v = std::min(lo_v, cv - rv);
    hi_v = std::max(hi_v, cv + rv);
  }
  // One cell of margin below (rounding), two above (the bilinear neighbour, rounding).
  const long base_u = static_cast<long>(std::floor(lo_u)) - 1;
  const long base_v = static_cast<long>(std::floor(lo_v)) - 1;
  const long width = static_cast<long>(std::floor(hi_u)) + 3 - base_u;
  const long height = static_cast<long>(std::floor(hi_v)) + 3 - base_v;
  const std::size_t cells = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (scratch_.size() < cells) scratch_.resize(cells, 0.0f);

  // Single precision in the hot loops: a kernel cell's position needs 1e-5 cell and a dose 1e-7
  // relative, far inside float's 24 bits, and halving the width lets the position pass run on
  // four lanes. The position pass writes each cell's target and weights, the scatter pass adds
  // them: split so that the first vectorises.
  float* const g = scratch_.data();
  const float* const kx = kernel.centre_x_f().data();
  const float* const ky = kernel.centre_y_f().data();
  const float* const ke = kernel.values_f().data();
  // The padded length: a multiple of kLanes (UvKernel pads with zero-dose cells).
  const std::size_t m = kernel.centre_x_f().size();
  if (target_.size() < m) {
    target_.resize(m);
    weights_.resize(4 * m);
  }
  std::int32_t* const target = target_.data();
  float* const w00 = weights_.data();
  float* const w10 = w00 + m;
  float* const w01 = w10 + m;
  float* const w11 = w01 + m;
  const std::int32_t w = static_cast<std::int32_t>(width);
  const float dose_weight = static_cast<float>(weight);
  for (std::size_t k = first; k < last; ++k) {
    const Sample& s = samples_[k];
    const float u0 = static_cast<float>(s.u - static_cast<double>(base_u));
    const float v0 = static_cast<float>(s.v - static_cast<double>(base_v));
    const float cs = static_cast<float>(s.cos_yaw);
    const float sn = static_cast<float>(s.sin_yaw);
    place_cells(kx, ky, ke, m, u0, v0, cs, sn, dose_weight, w, target, w00, w10, w01, w11);
    for (std::size_t q = 0; q < m; ++q) {
      float* const cell = g + target[q];
      cell[0] += w00[q];
      cell[1] += w10[q];
      cell[w] += w01[q];
      cell[w + 1] += w11[q];
    }
  }

  // Read out and clear, dropping cells off the grid.
  for (long b = 0; b < height; ++b) {
    const long iy = base_v + b;
    float* const line = g + b * width;
    const bool row_on = iy >= 0 && iy < grid.rows;
    for (long a = 0; a < width; ++a) {
      const float dose = line[a];
      if (dose == 0.0f) continue;
      line[a] = 0.0f;
      const long ix = base_u + a;
      if (row_on && ix >= 0 && ix < grid.columns) {
        doses.push_back({{static_cast<int>(ix), static_cast<int>(iy)}, dose});
      }
    }
  }
}

}  // namespace habanero::optics

namespace habanero::optics {

void UvDoseSweep::sweep_path(const UvKernel& kernel, std::span<const PlanarPose> poses,
                             double dt_per_leg, const FloorGrid& grid,
                             std::vector<photochromic::CellDose>& doses) {
  last_samples_ = 0;
  if (poses.size() < 2) throw std::invalid_argument("UV dose: a path needs at least 2 poses");
  const double c = grid.cell_size;
  if (!(std::abs(kernel.cell_size() - c) <= 1e-9 * c)) {
    throw std::invalid_argument("UV dose: kernel cell size " + core::format_number(kernel.cell_size()) +
                                " m differs from the floor's " + core::format_number(c) + " m");
  }
  for (const auto& p : poses) {
    if (!finite(p)) throw std::invalid_argument("UV dose: non-finite pose on a path");
  }
  if (!(dt_per_leg >= 0.0) || !std::isfinite(dt_per_leg)) {
    throw std::invalid_argument("UV dose: leg duration " + core::format_number(dt_per_leg) + " s");
  }
  if (kernel.empty() || dt_per_leg == 0.0 || grid.columns <= 0 || grid.rows <= 0) return;

  const std::size_t legs = poses.size() - 1;
  double longest = 0.0;
  for (std::size_t l = 0; l < legs; ++l) {
    const auto& a = poses[l];
    const auto& b = poses[l + 1];
    const double dyaw = std::remainder(b.yaw - a.yaw, 2.0 * std::numbers::pi);
    longest = std::max(longest, (std::hypot(b.x - a.x, b.y - a.y) + std::abs(dyaw) * kernel.reach()) / c);
  }
  const double wanted = std::ceil(2.0 * longest);
  if (!(wanted <= 1e6)) {
    throw std::invalid_argument("UV dose: a leg of " + core::format_number(longest) +
                                " cells in one sub-step: the pose jumped");
  }
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(wanted));
  last_samples_ = static_cast<int>(n * legs);
  samples_.resize(n * legs);
  for (std::size_t l = 0; l < legs; ++l) {
    const auto& a = poses[l];
    const auto& b = poses[l + 1];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double dyaw = std::remainder(b.yaw - a.yaw, 2.0 * std::numbers::pi);
    for (std::size_t k = 0; k < n; ++k) {
      const double t = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
      const double yaw = a.yaw + t * dyaw;
      samples_[l * n + k] = {(a.x + t * dx - grid.x_min) / c - 0.5,
                             (a.y + t * dy - grid.y_min) / c - 0.5, std::cos(yaw), std::sin(yaw)};
    }
  }
  const double extent = std::max(kernel.max_centre_x() - kernel.min_centre_x(),
                                 kernel.max_centre_y() - kernel.min_centre_y());
  const std::size_t piece =
      std::max<std::size_t>(16 * legs, static_cast<std::size_t>(2.0 * extent));
  const double weight = dt_per_leg / static_cast<double>(n);
  const std::size_t total = samples_.size();
  for (std::size_t first = 0; first < total; first += piece) {
    deposit(kernel, first, std::min(total, first + piece), weight, grid, doses);
  }
}

}  // namespace habanero::optics
