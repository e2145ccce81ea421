#include "optics/camera_floor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
  const Rgb& a = table[static_cast<int>(std::clamp(x, 0.0, 1.0) * kTableSteps + 0.5)];
  return {grey * a.r, grey * a.g, grey * a.b};
}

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
  tile_lit_.assign(static_cast<std::size_t>(tiles_x_) * tiles_y, 0);
  tile_grey_.assign(tile_lit_.size(), 255);
  for (std::size_t k = 0; k < tile_grey_.size(); ++k) {
    const std::uint8_t* g = &cell_grey_[k << (2 * kTileShift)];
    const bool uniform = std::all_of(g, g + (1 << (2 * kTileShift)), [&](std::uint8_t v) { return v == g[0]; });
    tile_grey_[k] = uniform ? g[0] : kMixedGrey;
  }
  rebuild(t);
  set_time(t);
}

void MirroredPhotochromicFloor::store(photochromic::CellIndex cell, double t, const Growth& growth) {
  // A cell named in a refresh but never lit (a zero dose) stays white and unseen, so the
  // mirror's count keeps matching the field's touched cells.
  if (!field_.touched(cell)) return;
  put(slot(cell), field_.population_fractions(cell, t), growth);
}

void MirroredPhotochromicFloor::put(std::size_t i, const Growth& coloured, const Growth& growth) {
  for (int p = 0; p < photochromic::kPopulations; ++p) {
    amplitude_[i][p] = static_cast<float>(coloured[p] * growth[p]);
  }
  tile_lit_[i >> (2 * kTileShift)] = 1;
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
  for (int p = 0; p < photochromic::kPopulations; ++p) growth[p] = std::exp(rate_[p] * (t - epoch_));
  return growth;
}

void MirroredPhotochromicFloor::rebuild(double t) {
  for (int p = 0; p < photochromic::kPopulations; ++p) {
    rate_[p] = field_.fading_rate(static_cast<photochromic::Population>(p));
  }
  epoch_ = t;
  std::fill(amplitude_.begin(), amplitude_.end(), std::array<float, photochromic::kPopulations>{});
  std::fill(seen_.begin(), seen_.end(), 0);
  std::fill(tile_lit_.begin(), tile_lit_.end(), 0);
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
    throw std::logic_error("MirroredPhotochromicFloor::refresh_last_batch: the field's last "
                           "change was not a batch exposure (use refresh(doses) instead)");
  }
  const Growth growth = growth_at(t_end);
  field_.for_each_last_exposed([&](photochromic::CellIndex cell,
                                   const photochromic::CellState& state) {
    if (state.time != t_end) {
      throw std::logic_error("MirroredPhotochromicFloor::refresh_last_batch: the last exposure "
                             "ended at " + std::to_string(state.time) + " s, not " +
                             std::to_string(t_end) + " s");
    }
    Growth coloured{};
    for (int p = 0; p < photochromic::kPopulations; ++p) coloured[p] = state.population[p].coloured;
    put(slot(cell), coloured, growth);
  });
}

void MirroredPhotochromicFloor::refresh(photochromic::CellIndex cell, double t_end) {
  const photochromic::CellDose one{cell, 0.0};
  refresh(std::span<const photochromic::CellDose>(&one, 1), t_end);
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

void MirroredPhotochromicFloor::reflectance(std::span<const Eigen::Vector2d> points,
                                            std::span<Rgb> out) const {
  constexpr float kGreyStep = 1.0f / 255.0f;
  const int last_column = field_.columns() - 1;
  const int last_row = field_.rows() - 1;
  // Two passes: the first finds every point's cell, answers the points off the field or on
  // tiles no robot has lit, and lists the others with their slot, prefetching the slot's
  // amplitudes; the second reads them. The mirror is larger than the cache, and a short second
  // loop keeps many of its loads in flight at once (one pass stalled on each in turn).
  lit_points_.resize(points.size());
  std::size_t n_lit = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector2d& p = points[k];
    if (!(p.x() >= x_min_ && p.x() <= x_max_ && p.y() >= y_min_ && p.y() <= y_max_)) {
      out[k] = coating(table_, 0.0, grey_ ? static_cast<float>(grey_(p)) : 1.0f);
      continue;
    }
    // PhotochromicField::cell_at's arithmetic, with a multiplication for its division: a point
    // within rounding of a cell edge may land in the neighbouring cell.
    const photochromic::CellIndex cell{
        std::min(last_column, static_cast<int>((p.x() - x_min_) * inverse_cell_)),
        std::min(last_row, static_cast<int>((p.y() - y_min_) * inverse_cell_))};
    const std::size_t i = slot(cell);
    const std::size_t tile = i >> (2 * kTileShift);
    if (!tile_lit_[tile]) {
      // All amplitudes 0: the same value as below with x = 0, without touching them.
      const int g = tile_grey_[tile] != kMixedGrey ? tile_grey_[tile] : cell_grey_[i];
      out[k] = coating(table_, 0.0, static_cast<float>(g) * kGreyStep);
      continue;
    }
    __builtin_prefetch(&amplitude_[i]);
    lit_points_[n_lit++] = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(i)};
  }
  for (std::size_t n = 0; n < n_lit; ++n) {
    const auto [k, i] = lit_points_[n];
    const auto& a = amplitude_[i];
    out[k] = coating(table_, a[0] * decay_f_[0] + a[1] * decay_f_[1], cell_grey_[i] * kGreyStep);
  }
}

}  // namespace habanero::optics
