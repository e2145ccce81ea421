#include "optics/camera_floor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "core/simd.h"

namespace habanero::optics {

namespace {

// Coating reflectance at x = k / kTableSteps, the nearest entry used: within 0.12 of an 8-bit
// level of the formula (slope ≤ 2.3 R_white per unit x at the shipped densities), where three
// exp() per floor pixel would cost more than the rest of the pixel.
constexpr int kTableSteps = 2048;

std::vector<Rgb> coating_table(const photochromic::PhotochromicMaterial& material) {
  std::vector<Rgb> table(kTableSteps + 1);
  for (int k = 0; k <= kTableSteps; ++k) {
    const Eigen::Vector3d r =
        photochromic::reflectance(material, static_cast<double>(k) / kTableSteps);
    table[k] = {static_cast<float>(r[0]), static_cast<float>(r[1]), static_cast<float>(r[2])};
  }
  return table;
}

inline Rgb coating(const std::vector<Rgb>& table, double x, float grey) {
  // A NaN x (only from a broken state) reads entry 0, as the AVX2 pass's max/min do, instead of
  // an index from an undefined conversion.
  if (!(x >= 0.0)) x = 0.0;
  const Rgb& a = table[static_cast<int>(std::clamp(x, 0.0, 1.0) * kTableSteps + 0.5)];
  return {grey * a.r, grey * a.g, grey * a.b};
}

#if defined(__x86_64__)
// What MirroredPhotochromicFloor::reflectance's AVX2 pass reads, as plain values.
struct MirrorLayout {
  double x_min, x_max, y_min, y_max, inverse_cell;
  int last_column, last_row, tiles_x, tile_shift;
  std::uint32_t tile_mixed;  // the flags of tile_info
  std::uint32_t tile_lit;
  const std::uint32_t* tile_info;
  const std::uint8_t* cell_grey;
  const void* amplitude;  // 8 bytes per slot
  // The coating table, one entry of padding (16-byte loads); entry 0 is the uncoloured white.
  const Rgb* table;
  float decay_0, decay_1;
  int table_steps;
};

// The lit read of 4 slots (both passes of reflectance()): x = A_0 D_0 + A_1 D_1 in float and
// the table index from x in double (clamped to [0, 1]: NaN reads entry 0), as the portable code
// computes them.
__attribute__((target("avx2"), always_inline)) inline void lit_index4(const char* amplitude,
                                                                      const std::uint32_t* slots,
                                                                      __m128 decay_0,
                                                                      __m128 decay_1, int steps,
                                                                      std::int32_t* index) {
  auto pair = [&](std::uint32_t i) {  // A0 A1 of slot i in the low 8 bytes
    return _mm_castsi128_ps(
        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(amplitude + 8 * std::size_t{i})));
  };
  const __m128 a01 = _mm_movelh_ps(pair(slots[0]), pair(slots[1]));  // A0 A1 of slots 0 and 1
  const __m128 a23 = _mm_movelh_ps(pair(slots[2]), pair(slots[3]));
  const __m128 first = _mm_shuffle_ps(a01, a23, _MM_SHUFFLE(2, 0, 2, 0));
  const __m128 second = _mm_shuffle_ps(a01, a23, _MM_SHUFFLE(3, 1, 3, 1));
  const __m128 x = _mm_add_ps(_mm_mul_ps(first, decay_0), _mm_mul_ps(second, decay_1));
  const __m256d clamped =
      _mm256_min_pd(_mm256_max_pd(_mm256_cvtps_pd(x), _mm256_setzero_pd()), _mm256_set1_pd(1.0));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(index),
                   _mm256_cvttpd_epi32(_mm256_add_pd(
                       _mm256_mul_pd(clamped, _mm256_set1_pd(static_cast<double>(steps))),
                       _mm256_set1_pd(0.5))));
}

// The grey of 4 slots in float, cell_grey / 255 as the portable code computes it.
__attribute__((target("avx2"), always_inline)) inline __m128 cell_grey4(
    const std::uint8_t* cell_grey, const std::uint32_t* slots) {
  return _mm_mul_ps(_mm_cvtepi32_ps(_mm_setr_epi32(cell_grey[slots[0]], cell_grey[slots[1]],
                                                   cell_grey[slots[2]], cell_grey[slots[3]])),
                    _mm_set1_ps(1.0f / 255.0f));
}

// Both passes of reflectance(), 4 points at a time, in one pass on the AVX2 path: the same
// arithmetic as the portable loops (double subtraction, multiplication and truncation for the
// cell; integer slot arithmetic; the second pass's float and double operations for every
// point, which on an unlit point give the first pass's dark value), so the same cells and
// values. A block with a point off the field is left whole to the portable loops, its first
// index appended to `blocks_left`. Returns the points covered.
// With kBlobs (reflectance_for_blobs): a block of four points on unlit tiles whose greys
// skip_grey marks is black, without its table look-ups.
template <bool kBlobs>
__attribute__((target("avx2"))) std::size_t locate_avx2(const MirrorLayout& m,
                                                        const Eigen::Vector2d* point, std::size_t n,
                                                        Rgb* result, std::uint32_t* blocks_left,
                                                        std::size_t* n_left,
                                                        const std::uint8_t* skip_grey = nullptr) {
  const __m256d x_min = _mm256_set1_pd(m.x_min), x_max = _mm256_set1_pd(m.x_max);
  const __m256d y_min = _mm256_set1_pd(m.y_min), y_max = _mm256_set1_pd(m.y_max);
  const __m256d inverse = _mm256_set1_pd(m.inverse_cell);
  const __m128i last_column = _mm_set1_epi32(m.last_column);
  const __m128i last_row = _mm_set1_epi32(m.last_row);
  const __m128i tiles_x = _mm_set1_epi32(m.tiles_x);
  const __m128i in_tile = _mm_set1_epi32((1 << m.tile_shift) - 1);
  const __m128i low_byte = _mm_set1_epi32(0xff);
  const __m128i mixed_flag = _mm_set1_epi32(static_cast<int>(m.tile_mixed));
  const __m128i lit_flag = _mm_set1_epi32(static_cast<int>(m.tile_lit));
  const __m128 grey_step = _mm_set1_ps(1.0f / 255.0f);
  const __m128i shift = _mm_cvtsi32_si128(m.tile_shift);
  const __m128i double_shift = _mm_cvtsi32_si128(2 * m.tile_shift);
  const __m128 decay_0 = _mm_set1_ps(m.decay_0);
  const __m128 decay_1 = _mm_set1_ps(m.decay_1);
  const __m128i rgb_lanes = _mm_setr_epi32(-1, -1, -1, 0);
  const std::uint32_t* tile_info = m.tile_info;
  const auto* amplitude = static_cast<const char*>(m.amplitude);
  std::size_t left_count = *n_left;
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d p01 = _mm256_loadu_pd(point[k].data());      // x0 y0 x1 y1
    const __m256d p23 = _mm256_loadu_pd(point[k + 2].data());  // x2 y2 x3 y3
    // unpack gives (0, 2, 1, 3); the permutation puts the points back in order.
    const __m256d xs = _mm256_permute4x64_pd(_mm256_unpacklo_pd(p01, p23), 0xd8);
    const __m256d ys = _mm256_permute4x64_pd(_mm256_unpackhi_pd(p01, p23), 0xd8);
    const __m256d inside = _mm256_and_pd(
        _mm256_and_pd(_mm256_cmp_pd(xs, x_min, _CMP_GE_OQ), _mm256_cmp_pd(xs, x_max, _CMP_LE_OQ)),
        _mm256_and_pd(_mm256_cmp_pd(ys, y_min, _CMP_GE_OQ), _mm256_cmp_pd(ys, y_max, _CMP_LE_OQ)));
    if (_mm256_movemask_pd(inside) != 0xf) {
      blocks_left[left_count++] = static_cast<std::uint32_t>(k);
      continue;
    }
    const __m128i ix = _mm_min_epi32(
        last_column, _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_sub_pd(xs, x_min), inverse)));
    const __m128i iy = _mm_min_epi32(
        last_row, _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_sub_pd(ys, y_min), inverse)));
    const __m128i tile =
        _mm_add_epi32(_mm_mullo_epi32(_mm_sra_epi32(iy, shift), tiles_x), _mm_sra_epi32(ix, shift));
    const __m128i slot = _mm_add_epi32(
        _mm_sll_epi32(tile, double_shift),
        _mm_or_si128(_mm_sll_epi32(_mm_and_si128(iy, in_tile), shift), _mm_and_si128(ix, in_tile)));
    alignas(16) std::uint32_t tiles[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(tiles), tile);
    const __m128i info = _mm_setr_epi32(tile_info[tiles[0]], tile_info[tiles[1]],
                                        tile_info[tiles[2]], tile_info[tiles[3]]);
    float* const out = &result[k].r;
    static_assert(sizeof(Rgb) == 3 * sizeof(float), "Rgb: three packed floats");
    // The tile's grey, or on a tile of mixed grey (patch edges only) the cell's: on a tile of
    // uniform grey every cell holds the tile's, so the lit read needs no cell look-up either.
    __m128i grey_level = _mm_and_si128(info, low_byte);
    const __m128i mixed = _mm_cmpeq_epi32(_mm_and_si128(info, mixed_flag), mixed_flag);
    alignas(16) std::uint32_t slots[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(slots), slot);
    if (_mm_movemask_ps(_mm_castsi128_ps(mixed)) != 0) {
      const __m128i cells = _mm_setr_epi32(m.cell_grey[slots[0]], m.cell_grey[slots[1]],
                                           m.cell_grey[slots[2]], m.cell_grey[slots[3]]);
      grey_level = _mm_blendv_epi8(grey_level, cells, mixed);
    }
    const __m128 grey = _mm_mul_ps(_mm_cvtepi32_ps(grey_level), grey_step);
    // A block with a lit tile is read as the second pass reads a lit point, whatever each
    // point's own tile (blocks on and off the trails alternate unpredictably): a point of an
    // unlit tile, or an unlit cell, has zero amplitudes, and x = 0 gives entry 0, the white,
    // times the grey: the portable dark value's bits. A block of four unlit tiles (the whole
    // floor of a swarm that lays nothing; 8 % of such a run) takes entry 0 without loading the
    // amplitudes, which miss the cache.
    alignas(16) std::int32_t index[4];
    if (_mm_testz_si128(info, lit_flag)) {
      if constexpr (kBlobs) {
        alignas(16) std::int32_t level[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(level), grey_level);
        if (skip_grey[level[0]] & skip_grey[level[1]] & skip_grey[level[2]] &
            skip_grey[level[3]]) {
          std::memset(out, 0, 4 * sizeof(Rgb));
          continue;
        }
      }
      _mm_store_si128(reinterpret_cast<__m128i*>(index), _mm_setzero_si128());
    } else {
      lit_index4(amplitude, slots, decay_0, decay_1, m.table_steps, index);
    }
    // Entry and grey per point; the 16-byte stores overlap forward (each next one rewrites the
    // previous one's fourth float), the last one masked.
    _mm_storeu_ps(out,
                  _mm_mul_ps(_mm_shuffle_ps(grey, grey, 0x00), _mm_loadu_ps(&m.table[index[0]].r)));
    _mm_storeu_ps(out + 3,
                  _mm_mul_ps(_mm_shuffle_ps(grey, grey, 0x55), _mm_loadu_ps(&m.table[index[1]].r)));
    _mm_storeu_ps(out + 6,
                  _mm_mul_ps(_mm_shuffle_ps(grey, grey, 0xaa), _mm_loadu_ps(&m.table[index[2]].r)));
    _mm_maskstore_ps(
        out + 9, rgb_lanes,
        _mm_mul_ps(_mm_shuffle_ps(grey, grey, 0xff), _mm_loadu_ps(&m.table[index[3]].r)));
  }
  *n_left = left_count;
  return k;
}

// The second pass of reflectance() for the portable first pass's lit points, 4 at a time
// (lit_index4, cell_grey4), then grey · entry in float, as the portable loop computes them.
// `table` must have one entry of padding (a 16-byte load reads a whole Rgb and the next float).
__attribute__((target("avx2"))) std::size_t shade_lit_avx2(const std::array<std::uint32_t, 2>* lit,
                                                           std::size_t n, const void* amplitude,
                                                           const std::uint8_t* cell_grey,
                                                           const Rgb* table, float decay_0,
                                                           float decay_1, int steps, Rgb* result) {
  const auto* amp = static_cast<const char*>(amplitude);  // 8 bytes (two floats) per slot
  const __m128 d0 = _mm_set1_ps(decay_0);
  const __m128 d1 = _mm_set1_ps(decay_1);
  const __m128i rgb_lanes = _mm_setr_epi32(-1, -1, -1, 0);
  std::size_t q = 0;
  for (; q + 4 <= n; q += 4) {
    const std::uint32_t slots[4] = {lit[q][1], lit[q + 1][1], lit[q + 2][1], lit[q + 3][1]};
    alignas(16) std::int32_t index[4];
    alignas(16) float grey[4];
    lit_index4(amp, slots, d0, d1, steps, index);
    _mm_store_ps(grey, cell_grey4(cell_grey, slots));
    for (int lane = 0; lane < 4; ++lane) {
      const __m128 entry = _mm_loadu_ps(&table[index[lane]].r);
      _mm_maskstore_ps(&result[lit[q + lane][0]].r, rgb_lanes,
                       _mm_mul_ps(_mm_set1_ps(grey[lane]), entry));
    }
  }
  return q;
}
#endif

#if defined(__x86_64__)
// reflectance_for_blobs()'s plain floor, 4 points at a time: black where all four lie on the
// field (the portable loop's comparisons); a block with a point off it is left to the portable
// loop, its first index appended to `blocks_left`. Returns the points covered.
__attribute__((target("avx2"))) std::size_t black_on_field_avx2(
    const Eigen::Vector2d* point, std::size_t n, double x_min, double x_max, double y_min,
    double y_max, Rgb* result, std::uint32_t* blocks_left, std::size_t* n_left) {
  const __m256d lo = _mm256_setr_pd(x_min, y_min, x_min, y_min);
  const __m256d hi = _mm256_setr_pd(x_max, y_max, x_max, y_max);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d p01 = _mm256_loadu_pd(point[k].data());  // x0 y0 x1 y1
    const __m256d p23 = _mm256_loadu_pd(point[k + 2].data());
    const __m256d inside =
        _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(p01, lo, _CMP_GE_OQ), _mm256_cmp_pd(p01, hi, _CMP_LE_OQ)),
                      _mm256_and_pd(_mm256_cmp_pd(p23, lo, _CMP_GE_OQ), _mm256_cmp_pd(p23, hi, _CMP_LE_OQ)));
    if (_mm256_movemask_pd(inside) != 0xf) {
      blocks_left[(*n_left)++] = static_cast<std::uint32_t>(k);
      continue;
    }
    std::fill_n(result + k, 4, Rgb{});
  }
  return k;
}
#endif

// Rebase the mirror's epoch before e^{k (t − T)} grows past e^60 (floats hold e^88).
constexpr double kMaxEpochExponent = 60.0;

}  // namespace

// ---------------------------------------------------------------------------------------------
// PhotochromicFloor

PhotochromicFloor::PhotochromicFloor(const photochromic::PhotochromicField& field, FloorGrey grey)
    : field_(field), grey_(std::move(grey)), table_(coating_table(field.material())) {}

void PhotochromicFloor::reflectance(std::span<const Eigen::Vector2d> points,
                                    std::span<Rgb> out) const {
  // A floor that never received UV is white everywhere: skip the cell look-ups entirely.
  const bool any_colour = field_.touched_cells() > 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const float grey = grey_ ? static_cast<float>(grey_(points[k])) : 1.0f;
    double x = 0.0;
    if (any_colour && grey > 0.0f) {
      if (const auto cell = field_.cell_at(points[k])) x = field_.coloured_fraction(*cell, time_);
    }
    out[k] = coating(table_, x, grey);
  }
}

// ---------------------------------------------------------------------------------------------
// MirroredPhotochromicFloor

MirroredPhotochromicFloor::MirroredPhotochromicFloor(const photochromic::PhotochromicField& field,
                                                     const FloorGrey& grey, double t)
    : field_(field), grey_(grey), table_(coating_table(field.material())) {
  table_.push_back({});  // padding for the AVX2 pass's 16-byte loads; never an entry
  cell_size_ = field.cell_size();
  inverse_cell_ = 1.0 / cell_size_;
  const Eigen::Vector2d first = field.cell_centre({0, 0});
  x_min_ = first.x() - 0.5 * cell_size_;
  y_min_ = first.y() - 0.5 * cell_size_;
  // The far edges, which the field does not publish, as cell_at() tests them (the last column
  // and row may extend past them): bisection between the last cell's near and far sides.
  auto edge = [&](bool along_x) {
    const int n = along_x ? field.columns() : field.rows();
    double lo = (along_x ? x_min_ : y_min_) + (n - 1) * cell_size_;  // inside
    double hi = (along_x ? x_min_ : y_min_) + (n + 1) * cell_size_;  // outside
    for (int k = 0; k < 200 && std::nextafter(lo, hi) < hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      const bool inside = along_x ? field.cell_at({mid, first.y()}).has_value()
                                  : field.cell_at({first.x(), mid}).has_value();
      (inside ? lo : hi) = mid;
    }
    return lo;
  };
  x_max_ = edge(true);
  y_max_ = edge(false);
  const int tile = 1 << kTileShift;
  tiles_x_ = (field.columns() + tile - 1) / tile;
  const int tiles_y = (field.rows() + tile - 1) / tile;
  const std::size_t slots = static_cast<std::size_t>(tiles_x_) * tiles_y * tile * tile;
  amplitude_.assign(slots, {});
  seen_.assign(slots, 0);
  cell_grey_.assign(slots, 255);
  if (grey) {
    for (int iy = 0; iy < field.rows(); ++iy) {
      for (int ix = 0; ix < field.columns(); ++ix) {
        const double g = std::clamp(grey(field.cell_centre({ix, iy})), 0.0, 1.0);
        cell_grey_[slot({ix, iy})] = static_cast<std::uint8_t>(std::lround(255.0 * g));
      }
    }
  }
  tile_info_.assign(static_cast<std::size_t>(tiles_x_) * tiles_y, 0);
  for (std::size_t k = 0; k < tile_info_.size(); ++k) {
    const std::uint8_t* g = &cell_grey_[k << (2 * kTileShift)];
    const bool uniform =
        std::all_of(g, g + (1 << (2 * kTileShift)), [&](std::uint8_t v) { return v == g[0]; });
    tile_info_[k] = uniform ? g[0] : kTileMixed;
  }
  std::array<bool, 256> present{};
  for (const std::uint8_t g : cell_grey_) present[g] = true;
  for (int g = 0; g < 256; ++g) {
    if (present[g]) greys_present_.push_back(static_cast<std::uint8_t>(g));
  }
  rebuild(t);
  set_time(t);
}

void MirroredPhotochromicFloor::store(photochromic::CellIndex cell, double t,
                                      const Growth& growth) {
  // A cell named in a refresh but never lit (a zero dose) stays white and unseen, so the
  // mirror's count keeps matching the field's touched cells.
  if (!field_.touched(cell)) return;
  put(slot(cell), field_.population_fractions(cell, t), growth);
}

void MirroredPhotochromicFloor::put(std::size_t i, const Growth& coloured, const Growth& growth) {
  for (int p = 0; p < photochromic::kPopulations; ++p) {
    amplitude_[i][p] = static_cast<float>(coloured[p] * growth[p]);
  }
  std::uint32_t& info = tile_info_[i >> (2 * kTileShift)];
  if (!(info & kTileLit)) {
    info |= kTileLit;
    ++lit_tiles_;
  }
  if (!seen_[i]) {
    seen_[i] = 1;
    ++seen_count_;
  }
}

void MirroredPhotochromicFloor::rebase_if_far(double t) {
  const double k_max = std::max(rate_[0], rate_[1]);
  if (k_max * (t - epoch_) > kMaxEpochExponent) rebase(t);
}

MirroredPhotochromicFloor::Growth MirroredPhotochromicFloor::growth_at(double t) {
  rebase_if_far(t);
  // e^{k_p (t − T)} once for a whole refresh: every cell of it is re-read at t.
  Growth growth{};
  for (int p = 0; p < photochromic::kPopulations; ++p)
    growth[p] = std::exp(rate_[p] * (t - epoch_));
  return growth;
}

void MirroredPhotochromicFloor::rebuild(double t) {
  for (int p = 0; p < photochromic::kPopulations; ++p) {
    rate_[p] = field_.fading_rate(static_cast<photochromic::Population>(p));
  }
  epoch_ = t;
  std::fill(amplitude_.begin(), amplitude_.end(), std::array<float, photochromic::kPopulations>{});
  std::fill(seen_.begin(), seen_.end(), 0);
  for (auto& info : tile_info_) info &= ~kTileLit;
  lit_tiles_ = 0;
  seen_count_ = 0;
  const Growth growth = growth_at(t);
  field_.for_each_touched([&](photochromic::CellIndex cell) { store(cell, t, growth); });
}

void MirroredPhotochromicFloor::rebase(double t) {
  // A_p e^{−k_p (t' − T)} = (A_p e^{−k_p (t − T)}) e^{−k_p (t' − t)}: exact re-expression.
  std::array<double, photochromic::kPopulations> factor{};
  for (int p = 0; p < photochromic::kPopulations; ++p)
    factor[p] = std::exp(-rate_[p] * (t - epoch_));
  for (auto& a : amplitude_) {
    for (int p = 0; p < photochromic::kPopulations; ++p) {
      a[p] = static_cast<float>(a[p] * factor[p]);
    }
  }
  epoch_ = t;
}

void MirroredPhotochromicFloor::refresh(std::span<const photochromic::CellDose> doses,
                                        double t_end) {
  const Growth growth = growth_at(t_end);
  for (const auto& d : doses) store(d.cell, t_end, growth);
}

void MirroredPhotochromicFloor::refresh_last_batch(double t_end) {
  if (!field_.last_batch_applied()) {
    throw std::logic_error(
        "MirroredPhotochromicFloor::refresh_last_batch: the field's last "
        "change was not a batch exposure (use refresh(doses) instead)");
  }
  const Growth growth = growth_at(t_end);
  field_.for_each_last_exposed(
      [&](photochromic::CellIndex cell, const photochromic::CellState& state) {
        if (state.time != t_end) {
          throw std::logic_error(
              "MirroredPhotochromicFloor::refresh_last_batch: the last exposure "
              "ended at " +
              std::to_string(state.time) + " s, not " + std::to_string(t_end) + " s");
        }
        Growth coloured{};
        for (int p = 0; p < photochromic::kPopulations; ++p)
          coloured[p] = state.population[p].coloured;
        put(slot(cell), coloured, growth);
      });
}

void MirroredPhotochromicFloor::refresh(photochromic::CellIndex cell, double t_end) {
  const photochromic::CellDose one{cell, 0.0};
  refresh(std::span<const photochromic::CellDose>(&one, 1), t_end);
}

void MirroredPhotochromicFloor::forget(std::span<const photochromic::CellIndex> released) {
  for (const auto cell : released) {
    const std::size_t i = slot(cell);
    amplitude_[i] = {};
    if (seen_[i]) {
      seen_[i] = 0;
      --seen_count_;
    }
  }
}

void MirroredPhotochromicFloor::set_time(double t) {
  bool rates_changed = false;
  for (int p = 0; p < photochromic::kPopulations; ++p) {
    rates_changed |= field_.fading_rate(static_cast<photochromic::Population>(p)) != rate_[p];
  }
  if (rates_changed) rebuild(t);  // a new temperature: every cell fades at a new rate from now
  if (field_.touched_cells() != seen_count_) {
    throw std::logic_error("MirroredPhotochromicFloor: the field has " +
                           std::to_string(field_.touched_cells()) + " cells touched by UV but " +
                           std::to_string(seen_count_) +
                           " were mirrored: refresh() must follow every field.expose()");
  }
  rebase_if_far(t);
  for (int p = 0; p < photochromic::kPopulations; ++p) {
    decay_[p] = std::exp(-rate_[p] * (t - epoch_));
    decay_f_[p] = static_cast<float>(decay_[p]);
  }
}

double MirroredPhotochromicFloor::coloured_fraction(photochromic::CellIndex cell) const {
  const auto& a = amplitude_[slot(cell)];
  return a[0] * decay_[0] + a[1] * decay_[1];
}

Rgb MirroredPhotochromicFloor::off_field(const Eigen::Vector2d& p) const {
  return coating(table_, 0.0, grey_ ? static_cast<float>(grey_(p)) : 1.0f);
}

void MirroredPhotochromicFloor::reflectance(std::span<const Eigen::Vector2d> points,
                                            std::span<Rgb> out) const {
  shade(points, out, false);
}

void MirroredPhotochromicFloor::reflectance_for_blobs(std::span<const Eigen::Vector2d> points,
                                                      std::span<Rgb> out,
                                                      const BlobBound& bound) const {
  constexpr float kGreyStep = 1.0f / 255.0f;
  // The uncoloured coating on each grey of the field, as shade() computes it, against the
  // frame's bound (a handful of greys: one on a plain white floor).
  bool every_grey = true;
  for (const std::uint8_t g : greys_present_) {
    skip_grey_[g] = bound.excludes(coating(table_, 0.0, static_cast<float>(g) * kGreyStep)) ? 1 : 0;
    every_grey = every_grey && skip_grey_[g];
  }
  if (lit_tiles_ != 0 || !every_grey) {
    shade(points, out, true);
    return;
  }
  // No robot has lit the floor and no grey of it can make a blob: black on the field, only the
  // points off it shaded (a swarm that lays nothing on a white floor).
  auto one = [&](std::size_t k) { out[k] = on_field(points[k]) ? Rgb{} : off_field(points[k]); };
  std::size_t done = 0;
#if defined(__x86_64__)
  if (core::simd::avx2()) {
    blocks_left_.resize(points.size() / 4 + 1);
    std::size_t n_left = 0;
    done = black_on_field_avx2(points.data(), points.size(), x_min_, x_max_, y_min_, y_max_,
                               out.data(), blocks_left_.data(), &n_left);
    for (std::size_t b = 0; b < n_left; ++b) {
      for (std::size_t k = blocks_left_[b]; k < blocks_left_[b] + 4; ++k) one(k);
    }
  }
#endif
  for (std::size_t k = done; k < points.size(); ++k) one(k);
}

void MirroredPhotochromicFloor::shade(std::span<const Eigen::Vector2d> points,
                                      std::span<Rgb> out, bool blobs) const {
  constexpr float kGreyStep = 1.0f / 255.0f;
  const int last_column = field_.columns() - 1;
  const int last_row = field_.rows() - 1;
  // Two passes: the first finds every point's cell, answers the points off the field or on
  // tiles no robot has lit, and lists the others with their slot, prefetching the slot's
  // amplitudes; the second reads them. The mirror is larger than the cache, and a short second
  // loop keeps many of its loads in flight at once (one pass stalled on each in turn).
  lit_points_.resize(points.size());
  std::size_t n_lit = 0;
  auto locate = [&](std::size_t k) {
    const Eigen::Vector2d& p = points[k];
    if (!on_field(p)) {
      out[k] = off_field(p);
      return;
    }
    // PhotochromicField::cell_at's arithmetic, with a multiplication for its division: a point
    // within rounding of a cell edge may land in the neighbouring cell.
    const photochromic::CellIndex cell{
        std::min(last_column, static_cast<int>((p.x() - x_min_) * inverse_cell_)),
        std::min(last_row, static_cast<int>((p.y() - y_min_) * inverse_cell_))};
    const std::size_t i = slot(cell);
    const std::size_t tile = i >> (2 * kTileShift);
    const std::uint32_t info = tile_info_[tile];
    if (!(info & kTileLit)) {
      // All amplitudes 0: the same value as below with x = 0, without touching them.
      const int g = (info & kTileMixed) ? cell_grey_[i] : static_cast<int>(info & 0xff);
      out[k] = blobs && skip_grey_[g] ? Rgb{} : coating(table_, 0.0, static_cast<float>(g) * kGreyStep);
      return;
    }
    __builtin_prefetch(&amplitude_[i]);
    lit_points_[n_lit++] = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(i)};
  };
  std::size_t done = 0;
  [[maybe_unused]] const bool wide = core::simd::avx2();
#if defined(__x86_64__)
  if (wide) {
    const MirrorLayout layout{x_min_,
                              x_max_,
                              y_min_,
                              y_max_,
                              inverse_cell_,
                              last_column,
                              last_row,
                              tiles_x_,
                              kTileShift,
                              kTileMixed,
                              kTileLit,
                              tile_info_.data(),
                              cell_grey_.data(),
                              amplitude_.data(),
                              table_.data(),
                              decay_f_[0],
                              decay_f_[1],
                              kTableSteps};
    blocks_left_.resize(points.size() / 4 + 1);
    std::size_t n_left = 0;
    done = blobs ? locate_avx2<true>(layout, points.data(), points.size(), out.data(),
                                     blocks_left_.data(), &n_left, skip_grey_.data())
                 : locate_avx2<false>(layout, points.data(), points.size(), out.data(),
                                      blocks_left_.data(), &n_left);
    for (std::size_t b = 0; b < n_left; ++b) {
      for (std::size_t k = blocks_left_[b]; k < blocks_left_[b] + 4; ++k) locate(k);
    }
  }
#endif
  for (std::size_t k = done; k < points.size(); ++k) locate(k);
  std::size_t shaded = 0;
#if defined(__x86_64__)
  if (wide) {
    shaded = shade_lit_avx2(lit_points_.data(), n_lit, amplitude_.data(), cell_grey_.data(),
                            table_.data(), decay_f_[0], decay_f_[1], kTableSteps, out.data());
  }
#endif
  for (std::size_t n = shaded; n < n_lit; ++n) {
    const auto [k, i] = lit_points_[n];
    const auto& a = amplitude_[i];
    out[k] = coating(table_, a[0] * decay_f_[0] + a[1] * decay_f_[1], cell_grey_[i] * kGreyStep);
  }
}

}  // namespace habanero::optics
