#include "photochromic/field.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/format.h"
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "core/simd.h"

namespace habanero::photochromic {

namespace {

// Column and row indices stay well inside int (the batch sort key packs the two into 64 bits).
constexpr double kMaxCellsAlong = 1 << 30;

std::string describe(CellIndex c) {
  return "(" + std::to_string(c.ix) + ", " + std::to_string(c.iy) + ")";
}

// Number of cells of side `cell` covering `length`: exact quotients that rounding has pushed
// just above an integer (20 m / 2 mm = 10000.000000000002) do not add a sliver column.
int cells_along(double length, double cell, const char* axis) {
  const double n = length / cell;
  if (!(n <= kMaxCellsAlong)) {
    throw std::invalid_argument(std::string("photochromic field: ") + axis +
                                " extent / cell size = " + core::format_number(n) +
                                ": too many cells");
  }
  const double nearest = std::round(n);
  const double count = std::abs(n - nearest) <= 1e-9 * std::max(1.0, n) ? nearest : std::ceil(n);
  return std::max(1, static_cast<int>(count));
}

#if defined(__x86_64__)
// The lit piece without fatigue of 4 cells (each already brought through its dark piece), lane i
// for cells[i]: the operations of combined_rise() and lit_without_fatigue() in their order
// (no fused multiply-add), so the same bits as PhotochromicField::advance().
__attribute__((target("avx2"))) void lit_piece_avx2(
    CellState* const cells[4], const double* k_uv, const double* rise_uv,
    const std::array<double, kPopulations>& dark_rise,
    const std::array<double, kPopulations>& fading_rate, double t_end) {
  static_assert(
      kPopulations == 2 && sizeof(PopulationState) == 2 * sizeof(double),
      "a cell's populations are the 4 doubles coloured, colourable, coloured, colourable");
  // Rows c0 k0 c1 k1 of the 4 cells, transposed to one vector per quantity.
  const __m256d row0 = _mm256_loadu_pd(&cells[0]->population[0].coloured);
  const __m256d row1 = _mm256_loadu_pd(&cells[1]->population[0].coloured);
  const __m256d row2 = _mm256_loadu_pd(&cells[2]->population[0].coloured);
  const __m256d row3 = _mm256_loadu_pd(&cells[3]->population[0].coloured);
  const __m256d c01 = _mm256_unpacklo_pd(row0, row1);  // c0 of cells 0 1, c1 of cells 0 1
  const __m256d k01 = _mm256_unpackhi_pd(row0, row1);
  const __m256d c23 = _mm256_unpacklo_pd(row2, row3);
  const __m256d k23 = _mm256_unpackhi_pd(row2, row3);
  __m256d coloured[2] = {_mm256_permute2f128_pd(c01, c23, 0x20),
                         _mm256_permute2f128_pd(c01, c23, 0x31)};
  const __m256d colourable[2] = {_mm256_permute2f128_pd(k01, k23, 0x20),
                                 _mm256_permute2f128_pd(k01, k23, 0x31)};
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d k = _mm256_loadu_pd(k_uv);
  const __m256d own = _mm256_loadu_pd(rise_uv);
  for (int p = 0; p < kPopulations; ++p) {
    const __m256d rise =
        _mm256_add_pd(own, _mm256_mul_pd(_mm256_sub_pd(one, own), _mm256_set1_pd(dark_rise[p])));
    const __m256d decay = _mm256_sub_pd(one, rise);
    const __m256d stationary = _mm256_div_pd(_mm256_mul_pd(k, colourable[p]),
                                             _mm256_add_pd(k, _mm256_set1_pd(fading_rate[p])));
    coloured[p] = _mm256_add_pd(_mm256_mul_pd(coloured[p], decay), _mm256_mul_pd(stationary, rise));
  }
  const __m256d c_low = _mm256_permute2f128_pd(coloured[0], coloured[1], 0x20);  // cells 0 1
  const __m256d k_low = _mm256_permute2f128_pd(colourable[0], colourable[1], 0x20);
  const __m256d c_high = _mm256_permute2f128_pd(coloured[0], coloured[1], 0x31);  // cells 2 3
  const __m256d k_high = _mm256_permute2f128_pd(colourable[0], colourable[1], 0x31);
  _mm256_storeu_pd(&cells[0]->population[0].coloured, _mm256_unpacklo_pd(c_low, k_low));
  _mm256_storeu_pd(&cells[1]->population[0].coloured, _mm256_unpackhi_pd(c_low, k_low));
  _mm256_storeu_pd(&cells[2]->population[0].coloured, _mm256_unpacklo_pd(c_high, k_high));
  _mm256_storeu_pd(&cells[3]->population[0].coloured, _mm256_unpackhi_pd(c_high, k_high));
  for (int i = 0; i < 4; ++i) cells[i]->time = t_end;
}
#endif

}  // namespace

PhotochromicField::PhotochromicField(const PhotochromicMaterial& material, double x_min,
                                     double x_max, double y_min, double y_max, double cell_size)
    : material_(material),
      x_min_(x_min),
      x_max_(x_max),
      y_min_(y_min),
      y_max_(y_max),
      cell_size_(cell_size),
      temperature_(material.temperature) {
  const auto problems = material.validate();
  if (!problems.empty()) {
    std::string message = "photochromic field: invalid material";
    for (const auto& p : problems) message += "\n  " + p;
    throw std::invalid_argument(message);
  }
  const bool finite = std::isfinite(x_min) && std::isfinite(x_max) && std::isfinite(y_min) &&
                      std::isfinite(y_max) && std::isfinite(cell_size);
  if (!finite || !(x_max > x_min) || !(y_max > y_min) || !(cell_size > 0)) {
    throw std::invalid_argument("photochromic field: rectangle [" + core::format_number(x_min) +
                                ", " + core::format_number(x_max) + "] x [" +
                                core::format_number(y_min) + ", " + core::format_number(y_max) +
                                "] with cell size " + core::format_number(cell_size) +
                                ": needs finite x_min < x_max, y_min < y_max, cell size > 0");
  }
  columns_ = cells_along(x_max - x_min, cell_size, "x");
  rows_ = cells_along(y_max - y_min, cell_size, "y");
  for (int p = 0; p < kPopulations; ++p) share_[p] = material_.share(static_cast<Population>(p));
  update_rates();
}

void PhotochromicField::update_rates() {
  for (int p = 0; p < kPopulations; ++p) {
    fading_rate_[p] = material_.fading_rate(static_cast<Population>(p), temperature_);
  }
}

std::optional<CellIndex> PhotochromicField::cell_at(const Eigen::Vector2d& p) const {
  if (!(p.x() >= x_min_ && p.x() <= x_max_ && p.y() >= y_min_ && p.y() <= y_max_)) {
    return std::nullopt;
  }
  // A point on the far edge belongs to the last cell.
  const int ix =
      std::min(columns_ - 1, static_cast<int>(std::floor((p.x() - x_min_) / cell_size_)));
  const int iy = std::min(rows_ - 1, static_cast<int>(std::floor((p.y() - y_min_) / cell_size_)));
  return CellIndex{ix, iy};
}

Eigen::Vector2d PhotochromicField::cell_centre(CellIndex cell) const {
  return {x_min_ + (cell.ix + 0.5) * cell_size_, y_min_ + (cell.iy + 0.5) * cell_size_};
}

void PhotochromicField::throw_cell_outside(CellIndex cell) const {
  throw std::out_of_range("photochromic field: cell " + describe(cell) + " outside the " +
                          std::to_string(columns_) + " x " + std::to_string(rows_) + " grid");
}

void PhotochromicField::throw_read_time(const CellState& state, double t) const {
  throw std::invalid_argument("photochromic field: time " + core::format_number(t) +
                              " s is before the cell's last update at " +
                              core::format_number(state.time) + " s (the field cannot look back)");
}

const CellState* PhotochromicField::find(CellIndex cell) const {
  const auto it = block_of_.find(block_key(cell));
  if (it == block_of_.end()) return nullptr;
  const Block& block = blocks_[it->second];
  const int k = slot(cell);
  return ((block.touched >> k) & 1u) ? &block.cells[k] : nullptr;
}

std::uint32_t PhotochromicField::block_index(CellIndex cell) {
  const std::uint32_t next =
      free_blocks_.empty() ? static_cast<std::uint32_t>(blocks_.size()) : free_blocks_.back();
  const auto [it, inserted] = block_of_.try_emplace(block_key(cell), next);
  if (inserted) {
    if (free_blocks_.empty()) {
      blocks_.emplace_back();
    } else {
      free_blocks_.pop_back();
      blocks_[next] = Block{};
    }
    blocks_[next].origin = {cell.ix & ~(kBlockSide - 1), cell.iy & ~(kBlockSide - 1)};
  }
  return it->second;
}

void PhotochromicField::set_release(double white_fraction, double interval) {
  if (!(white_fraction >= 0.0 && white_fraction <= 0.01)) {
    throw std::invalid_argument("photochromic field: white fraction " +
                                core::format_number(white_fraction) +
                                ": must be from 0 (release nothing) to 0.01");
  }
  if (!(interval > 0.0) || !std::isfinite(interval)) {
    throw std::invalid_argument("photochromic field: release interval " +
                                core::format_number(interval) + " s: must be finite and > 0");
  }
  white_fraction_ = white_fraction;
  release_interval_ = interval;
  next_release_ = -std::numeric_limits<double>::infinity();
}

double PhotochromicField::release_age() const {
  if (!(white_fraction_ > 0.0)) return std::numeric_limits<double>::infinity();
  double age = 0.0;
  for (int p = 0; p < kPopulations; ++p) {
    if (share_[p] > white_fraction_) {
      age = std::max(age, std::log(share_[p] / white_fraction_) / fading_rate_[p]);
    }
  }
  return age;
}

std::span<const CellIndex> PhotochromicField::release_faded(double t) {
  released_.clear();
  if (!(white_fraction_ > 0.0) || !(t >= next_release_)) return released_;
  if (!std::isfinite(t)) {
    throw std::invalid_argument("photochromic field: release time " + core::format_number(t));
  }
  next_release_ = t + release_interval_;
  // x_p(t) = x_p(t0) e^{-k_p (t - t0)} <= share_p e^{-k_p (t - t0)} <= white_fraction once
  // t - t0 >= ln(share_p / white_fraction) / k_p; the cell's own colourable fraction must still
  // be the fresh share_p (no fatigue), or forgetting it would not be exact to white_fraction.
  const double last_update = t - release_age();
  for (std::uint32_t b = 0; b < blocks_.size(); ++b) {
    Block& block = blocks_[b];
    if (block.touched == 0) continue;
    for (std::uint64_t bits = block.touched; bits != 0; bits &= bits - 1) {
      const int k = std::countr_zero(bits);
      const CellState& state = block.cells[k];
      if (!(state.time <= last_update)) continue;
      bool fresh = true;
      for (int p = 0; p < kPopulations; ++p) fresh &= state.population[p].colourable == share_[p];
      if (!fresh) continue;
      block.touched &= ~(std::uint64_t{1} << k);
      released_.push_back(
          {block.origin.ix + (k & (kBlockSide - 1)), block.origin.iy + (k >> kBlockShift)});
    }
    if (block.touched == 0) {
      block_of_.erase(block_key(block.origin));
      free_blocks_.push_back(b);
    }
  }
  if (!released_.empty()) last_batch_applied_ = false;
  touched_ -= released_.size();
  released_total_ += released_.size();
  return released_;
}

CellState& PhotochromicField::touch(CellIndex cell, double t) {
  return touch_in(blocks_[block_index(cell)], cell, t);
}

CellState& PhotochromicField::touch_in(Block& block, CellIndex cell, double t) {
  const int k = slot(cell);
  if (!((block.touched >> k) & 1u)) {
    block.touched |= std::uint64_t{1} << k;
    CellState& fresh = block.cells[k];
    for (int p = 0; p < kPopulations; ++p) fresh.population[p] = {0.0, share_[p]};
    fresh.time = t;
    latest_update_ = std::max(latest_update_, t);
    ++touched_;
  }
  return block.cells[k];
}

std::array<double, kPopulations> PhotochromicField::dark_rises(double duration) const {
  std::array<double, kPopulations> rise{};
  for (int p = 0; p < kPopulations; ++p) rise[p] = -std::expm1(-fading_rate_[p] * duration);
  return rise;
}

void PhotochromicField::dark_piece(CellState& state, double t_begin) const {
  // A cell lit again right after its last exposure (a trail being laid) has no dark piece.
  const double dark = t_begin - state.time;
  if (!(dark > 0.0)) return;
  for (int p = 0; p < kPopulations; ++p) {
    state.population[p] = evolve_population(state.population[p], 0.0, fading_rate_[p],
                                            material_.fatigue_per_conversion, dark);
  }
}

void PhotochromicField::advance(CellState& state, double k_uv, double rise_uv, double t_begin,
                                double t_end, const std::array<double, kPopulations>& dark_rise) {
  const double beta = material_.fatigue_per_conversion;
  const double duration = t_end - t_begin;
  // Dark since the last update, then lit: two exact pieces of a piecewise-constant irradiance.
  dark_piece(state, t_begin);
  // Without fatigue the lit piece's rise combines the cell's own r_uv with the batch's r_p
  // (dark_rise): one expm1 per cell instead of one per population.
  const bool combine = !(beta > 0.0) && k_uv > 0.0;
  for (int p = 0; p < kPopulations; ++p) {
    const PopulationState& s = state.population[p];
    state.population[p] = combine ? lit_without_fatigue(s, k_uv, fading_rate_[p],
                                                        combined_rise(rise_uv, dark_rise[p]))
                                  : evolve_population(s, k_uv, fading_rate_[p], beta, duration);
  }
  state.time = t_end;
  latest_update_ = std::max(latest_update_, t_end);
}

void PhotochromicField::expose(CellIndex cell, double irradiance, double t_begin, double t_end) {
  check_cell(cell);
  if (!(irradiance >= 0) || !std::isfinite(irradiance)) {
    throw std::invalid_argument("photochromic field: irradiance " +
                                core::format_number(irradiance) + " W/m^2 on cell " +
                                describe(cell) + ": must be finite and >= 0");
  }
  if (!std::isfinite(t_begin) || !std::isfinite(t_end) || !(t_end >= t_begin)) {
    throw std::invalid_argument("photochromic field: exposure [" + core::format_number(t_begin) +
                                ", " + core::format_number(t_end) +
                                "] s: needs finite t_begin <= t_end");
  }
  if (const CellState* existing = find(cell)) check_read_time(*existing, t_begin);
  last_batch_applied_ = false;
  // A cell in the dark needs no update: its state is evaluated exactly when read.
  if (irradiance == 0 || t_end == t_begin) return;
  const double k_uv = material_.colouring_per_irradiance * irradiance;
  advance(touch(cell, t_begin), k_uv, rise(k_uv * (t_end - t_begin)), t_begin, t_end,
          dark_rises(t_end - t_begin));
}

void PhotochromicField::expose(std::span<const CellDose> doses, double t_begin, double t_end) {
  if (!std::isfinite(t_begin) || !std::isfinite(t_end) || !(t_end > t_begin)) {
    throw std::invalid_argument("photochromic field: exposure [" + core::format_number(t_begin) +
                                ", " + core::format_number(t_end) +
                                "] s: needs finite t_begin < t_end");
  }
  pending_.clear();
  last_batch_applied_ = false;
  for (const CellDose& d : doses) {
    check_cell(d.cell);
    if (!(d.dose >= 0) || !std::isfinite(d.dose)) {
      throw std::invalid_argument("photochromic field: dose " + core::format_number(d.dose) +
                                  " J/m^2 on cell " + describe(d.cell) +
                                  ": must be finite and >= 0");
    }
    if (d.dose == 0) continue;
    // Raster order (row, then column): a sweep's doses come in it already (optics/uv_dose.h).
    pending_.push_back({(static_cast<std::uint64_t>(static_cast<std::uint32_t>(d.cell.iy)) << 32) |
                            static_cast<std::uint32_t>(d.cell.ix),
                        d.cell, d.dose});
  }
  // Consecutive cells of a row share a block for 8 columns and the next rows revisit the same
  // blocks: a small direct-mapped cache of block look-ups (by block column) saves most hash
  // look-ups. kNoBlock marks a block that does not exist yet.
  constexpr std::uint32_t kNoBlock = ~std::uint32_t{0};
  std::array<std::uint64_t, kBlockCache> cache_key;
  std::array<std::uint32_t, kBlockCache> cache_block{};
  cache_key.fill(~std::uint64_t{0});
  auto cached_block = [&](CellIndex cell, bool allocate) {
    const std::uint64_t key = block_key(cell);
    const std::size_t line = static_cast<std::size_t>(cell.ix >> kBlockShift) & (kBlockCache - 1);
    if (cache_key[line] != key || (allocate && cache_block[line] == kNoBlock)) {
      cache_key[line] = key;
      if (allocate) {
        cache_block[line] = block_index(cell);
      } else {
        const auto it = block_of_.find(key);
        cache_block[line] = it == block_of_.end() ? kNoBlock : it->second;
      }
    }
    return cache_block[line];
  };
  // No cell was updated after latest_update_, so a batch that begins then or later (every
  // control step of a swarm) needs no check per cell.
  if (!(t_begin >= latest_update_)) {
    for (const Pending& p : pending_) {
      const std::uint32_t b = cached_block(p.cell, false);
      if (b != kNoBlock && ((blocks_[b].touched >> slot(p.cell)) & 1u)) {
        check_read_time(blocks_[b].cells[slot(p.cell)], t_begin);
      }
    }
  }
  // Checked: from here on the batch is applied. Each cell's block (allocated if new), and
  // whether a cell comes twice: the block's bit of the cell in `named`, valid for the batch
  // numbered `batch` (both in the block's first cache line, which touch_in() reads anyway).
  if (++batch_number_ == 0) {  // after 2^32 batches: forget every block's number, restart at 1
    for (Block& block : blocks_) block.batch = 0;
    batch_number_ = 1;
  }
  bool repeated = false;
  for (Pending& p : pending_) {
    p.block = cached_block(p.cell, true);
    Block& block = blocks_[p.block];
    if (block.batch != batch_number_) {
      block.batch = batch_number_;
      block.named = 0;
    }
    const std::uint64_t bit = std::uint64_t{1} << slot(p.cell);
    repeated |= (block.named & bit) != 0;
    block.named |= bit;
  }
  // Each cell's doses are summed in ascending order (sorting by cell, then by dose), so the sum
  // of a repeated cell (several LEDs or robots on one cell) and hence the field do not depend on
  // the caller's order. Cells are independent of each other, so a batch without repeated cells
  // (a swarm's usual step: the robots' sweeps do not overlap) is applied in the given order.
  // A swarm's batch is a few sorted runs (one per robot's sweep piece), so a merge of runs sorts
  // it in a few linear passes.
  if (repeated) {
    sort_pending();
    std::size_t merged = 0;
    for (std::size_t i = 0; i < pending_.size(); ++i) {
      if (merged > 0 && pending_[merged - 1].order == pending_[i].order) {
        pending_[merged - 1].dose += pending_[i].dose;
      } else {
        pending_[merged++] = pending_[i];
      }
    }
    pending_.resize(merged);
  }
  const double duration = t_end - t_begin;
  const auto dark_rise = dark_rises(duration);
  // Each cell's own rise 1 − e^{−k_uv Δt}, for the whole batch at once (4 at a time on AVX2).
  const std::size_t n = pending_.size();
  rise_scratch_.resize(3 * n);
  double* const k_uv = rise_scratch_.data();
  double* const z = k_uv + n;
  double* const rises = z + n;
  for (std::size_t i = 0; i < n; ++i) {
    k_uv[i] = material_.colouring_per_irradiance * (pending_[i].dose / duration);
    z[i] = k_uv[i] * duration;
  }
  rise_batch(z, rises, n);
  std::size_t i = 0;
#if defined(__x86_64__)
  // Without fatigue, the lit piece of 4 cells at a time (each cell's dark piece first, as
  // advance() does it); a group with a zero k_uv (a denormal dose) goes to advance().
  if (core::simd::avx2() && !(material_.fatigue_per_conversion > 0.0)) {
    for (; i + 4 <= n; i += 4) {
      if (!(k_uv[i] > 0.0 && k_uv[i + 1] > 0.0 && k_uv[i + 2] > 0.0 && k_uv[i + 3] > 0.0)) {
        for (std::size_t j = i; j < i + 4; ++j) {
          const Pending& p = pending_[j];
          advance(touch_in(blocks_[p.block], p.cell, t_begin), k_uv[j], rises[j], t_begin, t_end,
                  dark_rise);
        }
        continue;
      }
      CellState* cells[4];
      for (int lane = 0; lane < 4; ++lane) {
        const Pending& p = pending_[i + static_cast<std::size_t>(lane)];
        CellState& state = touch_in(blocks_[p.block], p.cell, t_begin);
        dark_piece(state, t_begin);
        cells[lane] = &state;
      }
      lit_piece_avx2(cells, k_uv + i, rises + i, dark_rise, fading_rate_, t_end);
    }
    if (i > 0) latest_update_ = std::max(latest_update_, t_end);  // some cell was updated
  }
#endif
  for (; i < n; ++i) {
    const Pending& p = pending_[i];
    advance(touch_in(blocks_[p.block], p.cell, t_begin), k_uv[i], rises[i], t_begin, t_end,
            dark_rise);
  }
  last_batch_applied_ = true;
}

void PhotochromicField::sort_pending() {
  const auto less = [](const Pending& a, const Pending& b) {
    return a.order != b.order ? a.order < b.order : a.dose < b.dose;
  };
  const std::size_t n = pending_.size();
  runs_.clear();
  runs_.push_back(0);
  for (std::size_t i = 1; i < n; ++i) {
    if (less(pending_[i], pending_[i - 1])) runs_.push_back(i);
  }
  runs_.push_back(n);
  // Bottom-up: merge neighbouring runs into the scratch, then swap, until one run is left.
  while (runs_.size() > 2) {
    merge_scratch_.resize(n);
    std::size_t kept = 0;
    for (std::size_t r = 0; r + 1 < runs_.size(); r += 2) {
      const std::size_t a = runs_[r];
      const std::size_t m = runs_[r + 1];
      const std::size_t b = r + 2 < runs_.size() ? runs_[r + 2] : m;
      std::merge(pending_.begin() + static_cast<std::ptrdiff_t>(a),
                 pending_.begin() + static_cast<std::ptrdiff_t>(m),
                 pending_.begin() + static_cast<std::ptrdiff_t>(m),
                 pending_.begin() + static_cast<std::ptrdiff_t>(b),
                 merge_scratch_.begin() + static_cast<std::ptrdiff_t>(a), less);
      runs_[kept++] = a;
    }
    runs_[kept++] = n;
    runs_.resize(kept);
    pending_.swap(merge_scratch_);
  }
}

double PhotochromicField::coloured_fraction(CellIndex cell, double t) const {
  const auto parts = population_fractions(cell, t);
  double x = 0.0;
  for (double part : parts) x += part;
  return x;
}

std::array<double, kPopulations> PhotochromicField::population_fractions(CellIndex cell,
                                                                         double t) const {
  check_cell(cell);
  std::array<double, kPopulations> x{};
  const CellState* state = find(cell);
  if (state == nullptr) return x;
  check_read_time(*state, t);
  const double beta = material_.fatigue_per_conversion;
  const double dt = t - state->time;
  for (int p = 0; p < kPopulations; ++p) {
    // The same dark step settle() applies, so lazy and eager reads agree to rounding; a read at
    // the cell's last update (a camera mirroring a fresh exposure) is the stored state itself.
    x[p] = dt == 0.0
               ? state->population[p].coloured
               : evolve_population(state->population[p], 0.0, fading_rate_[p], beta, dt).coloured;
  }
  return x;
}

double PhotochromicField::colourable_fraction(CellIndex cell) const {
  check_cell(cell);
  const CellState* state = find(cell);
  if (state == nullptr) return 1.0;
  double c = 0.0;
  for (const auto& p : state->population) c += p.colourable;
  return c;
}

void PhotochromicField::settle(double t) {
  if (!std::isfinite(t))
    throw std::invalid_argument("photochromic field: settle time " + core::format_number(t));
  last_batch_applied_ = false;  // the states are no longer those at the batch's end
  for_each_touched([&](CellIndex cell) { check_read_time(*find(cell), t); });
  const double beta = material_.fatigue_per_conversion;
  for (Block& block : blocks_) {
    for (int k = 0; k < kBlockCells; ++k) {
      if (!((block.touched >> k) & 1u)) continue;
      CellState& state = block.cells[k];
      for (int p = 0; p < kPopulations; ++p) {
        state.population[p] =
            evolve_population(state.population[p], 0.0, fading_rate_[p], beta, t - state.time);
      }
      state.time = t;
      latest_update_ = std::max(latest_update_, t);
    }
  }
}

void PhotochromicField::set_temperature(double kelvin, double t) {
  if (!material_.arrhenius) {
    throw std::invalid_argument("photochromic field: set_temperature(" +
                                core::format_number(kelvin) +
                                " K) on a material without Arrhenius parameters");
  }
  if (!(kelvin > 0) || !std::isfinite(kelvin)) {
    throw std::invalid_argument("photochromic field: temperature " + core::format_number(kelvin) +
                                " K: must be > 0");
  }
  settle(t);
  temperature_ = kelvin;
  update_rates();
}

std::size_t PhotochromicField::storage_bytes() const {
  // Hash nodes hold the key, the value and a next pointer; buckets are one pointer each.
  using Node = std::pair<const std::uint64_t, std::uint32_t>;
  return sizeof(*this) + blocks_.capacity() * sizeof(Block) +
         free_blocks_.capacity() * sizeof(std::uint32_t) +
         released_.capacity() * sizeof(CellIndex) + block_of_.bucket_count() * sizeof(void*) +
         block_of_.size() * (sizeof(Node) + sizeof(void*)) +
         (pending_.capacity() + merge_scratch_.capacity()) * sizeof(Pending) +
         rise_scratch_.capacity() * sizeof(double) + runs_.capacity() * sizeof(std::size_t);
}

Eigen::Vector3d reflectance(const PhotochromicMaterial& material, double coloured_fraction) {
  Eigen::Vector3d r;
  for (int c = 0; c < 3; ++c) {
    r[c] = material.white_reflectance[c] *
           std::pow(10.0, -2.0 * material.coloured_density[c] * coloured_fraction);
  }
  return r;
}

double green_drop(const PhotochromicMaterial& material, double coloured_fraction) {
  // 1 − 10^(−z) via expm1 keeps precision for the faint colours near the threshold's tail.
  return -std::expm1(-2.0 * material.coloured_density[1] * coloured_fraction * std::log(10.0));
}

bool detectable(const PhotochromicMaterial& material, double coloured_fraction) {
  return green_drop(material, coloured_fraction) > material.detection_green_drop;
}

double detection_fraction(const PhotochromicMaterial& material) {
  return -std::log10(1.0 - material.detection_green_drop) / (2.0 * material.coloured_density[1]);
}

}  // namespace habanero::photochromic
