#pragma once
// The arena floor as the camera sees it: a base reflectance factor (grey patches: 1 white,
// 0 black or off the floor) under the photochromic coating,
//     R_c = grey(p) · R_white,c · 10^(−2 density_c x(p, t))     (docs/sources.md §3),
// with x the coating's coloured fraction (photochromic::PhotochromicField). Off the field's
// rectangle the coating is taken as uncoloured.
//
// Two adapters with the same output:
// * PhotochromicFloor reads the field for every floor pixel. Always current, but a field read
//   (hash look-up of the cell's block plus the closed-form dark decay) costs ~40–65 ns, and a
//   frame has ~1,200 floor pixels: 60 µs, five times the rest of the camera.
// * MirroredPhotochromicFloor keeps a dense copy of the field in the form the dark kinetics
//   makes cheap to read. In the dark each population decays as x_p(t) = x_p(t₀) e^{−k_p (t−t₀)},
//   so storing A_p = x_p(t₀) e^{k_p (t₀−T)} for an epoch T turns every read at time t into
//   Σ_p A_p · D_p with D_p = e^{−k_p (t−T)} computed once per frame: a cell index, a load and
//   two multiplies. The price: after every field.expose() the caller must refresh() the
//   exposed cells (their state changed under UV, which only the field can compute).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "optics/camera_scene.h"
#include "photochromic/field.h"

namespace habanero::optics {

/// Reflectance factor of the floor beneath the coating at a world point (metres): grey patches.
using FloorGrey = std::function<double(const Eigen::Vector2d&)>;

/// Reads the field at every sample.
class PhotochromicFloor : public FloorAppearance {
 public:
  /// `grey` may be empty (a uniformly white base). The field must outlive this object.
  PhotochromicFloor(const photochromic::PhotochromicField& field, FloorGrey grey);
  /// Time at which the coating is read, seconds (>= every cell's last exposure).
  void set_time(double t) { time_ = t; }
  void reflectance(std::span<const Eigen::Vector2d> points, std::span<Rgb> out) const override;

 private:
  const photochromic::PhotochromicField& field_;
  FloorGrey grey_;
  double time_ = 0.0;
  std::vector<Rgb> table_;  // coating reflectance vs x, see coating_table()
};

/// A dense mirror of the field, exact in the dark, refreshed where UV falls.
/// reflectance() uses scratch memory of the object: one caller at a time (as every camera of
/// a swarm renders in turn).
class MirroredPhotochromicFloor : public FloorAppearance {
 public:
  /// Mirrors `field` as it is at time `t` (seconds, >= every cell's last update): reads every
  /// touched cell once. `grey` (may be empty: white) is sampled once at every cell centre, so
  /// patch edges are resolved to the field's cell size and grey levels to 1/255. The field must
  /// outlive this object.
  MirroredPhotochromicFloor(const photochromic::PhotochromicField& field, const FloorGrey& grey,
                            double t);

  /// Must follow every field.expose(): re-reads the exposed cells at `t_end` (seconds, the end
  /// of that exposure).
  void refresh(std::span<const photochromic::CellDose> doses, double t_end);
  void refresh(photochromic::CellIndex cell, double t_end);
  /// Must follow every field.release_faded(): the released cells read white again.
  void forget(std::span<const photochromic::CellIndex> released);
  /// The same after a batch field.expose(doses, t_begin, t_end), without the doses: re-reads the
  /// cells that batch updated (PhotochromicField::for_each_last_exposed), no look-up per cell.
  /// Throws std::logic_error if the field changed otherwise since that batch.
  void refresh_last_batch(double t_end);

  /// Time at which the coating is read, seconds (>= every refresh). Re-reads the whole field if
  /// its fading rates changed (set_temperature). Throws std::logic_error if the field holds
  /// cells this mirror never saw (an exposure without refresh()).
  void set_time(double t);
  void reflectance(std::span<const Eigen::Vector2d> points, std::span<Rgb> out) const override;
  /// Black without shading: blocks of four points on tiles no robot has lit whose greys the
  /// bound excludes; while no tile is lit and the bound excludes every grey of the field, every
  /// point on the field.
  void reflectance_for_blobs(std::span<const Eigen::Vector2d> points, std::span<Rgb> out,
                             const BlobBound& bound) const override;

  /// Coloured fraction of the mirrored cell at the time of set_time() (for tests).
  double coloured_fraction(photochromic::CellIndex cell) const;

 private:
  // Cells are stored in 8 × 8 tiles (4 cm at 5 mm cells, one tile = 8 cache lines) so that the
  // samples of one ray, centimetres apart, share lines; 8 bytes per cell keep a 1.2 × 1.7 m
  // floor at 650 KB. With the cell index computed inline, a sample costs ~7 ns against ~60 ns
  // for a field read (bench_camera's swarm scene).
  static constexpr int kTileShift = 3;
  std::size_t slot(photochromic::CellIndex cell) const {
    const int tile = (cell.iy >> kTileShift) * tiles_x_ + (cell.ix >> kTileShift);
    return (static_cast<std::size_t>(tile) << (2 * kTileShift)) +
           (((cell.iy & ((1 << kTileShift) - 1)) << kTileShift) |
            (cell.ix & ((1 << kTileShift) - 1)));
  }
  using Growth = std::array<double, photochromic::kPopulations>;  // one value per population
  void rebuild(double t);
  void rebase(double t);
  // Rebases first if e^{k (t − T)} would leave the float range's comfort zone.
  void rebase_if_far(double t);
  // rebase_if_far(t), then e^{k_p (t − T)}: the factor of every amplitude stored at time t.
  Growth growth_at(double t);
  // Mirrors a touched cell read from the field at t (nothing for a cell never lit).
  void store(photochromic::CellIndex cell, double t, const Growth& growth);
  // Amplitudes coloured_p · growth_p into slot i, which becomes seen.
  void put(std::size_t i, const Growth& coloured, const Growth& growth);
  // Whether a point lies on the field (PhotochromicField::cell_at's bounds), and the
  // uncoloured coating on the grey function off it.
  bool on_field(const Eigen::Vector2d& p) const {
    return p.x() >= x_min_ && p.x() <= x_max_ && p.y() >= y_min_ && p.y() <= y_max_;
  }
  Rgb off_field(const Eigen::Vector2d& p) const;
  // reflectance(); with `blobs`, reflectance_for_blobs() once skip_grey_ is set for the frame.
  void shade(std::span<const Eigen::Vector2d> points, std::span<Rgb> out, bool blobs) const;

  const photochromic::PhotochromicField& field_;
  FloorGrey grey_;  // off the field only
  // The field's grid, for an inlined cell_at(): origin and far edges (metres), cell size (m).
  double x_min_ = 0.0;
  double y_min_ = 0.0;
  double x_max_ = 0.0;
  double y_max_ = 0.0;
  double cell_size_ = 0.0;
  double inverse_cell_ = 0.0;  // 1/m
  int tiles_x_ = 0;
  std::array<double, photochromic::kPopulations> rate_{};   // 1/s, as mirrored
  double epoch_ = 0.0;                                      // T, seconds
  std::array<double, photochromic::kPopulations> decay_{};  // e^{−k_p (t − T)} at set_time
  std::array<float, photochromic::kPopulations> decay_f_{};
  // A_p per cell, float: x is needed to ~1e-4 (a tenth of an 8-bit level) and A_p D_p stays
  // within float range between rebases (e^60).
  std::vector<std::array<float, photochromic::kPopulations>> amplitude_;
  std::vector<std::uint8_t> cell_grey_;  // grey in 1/255 steps (half a level at most)
  // Per tile: kTileLit once any of its cells was mirrored (else every amplitude is 0 and the
  // read skips them), and the grey its cells share in the low byte (kTileMixed if they differ):
  // on the portable path the reads of floor no robot has lit touch this small array only; the
  // AVX2 path takes the grey from it and reads every point's amplitudes without a branch.
  static constexpr std::uint32_t kTileMixed = 1u << 8;
  static constexpr std::uint32_t kTileLit = 1u << 9;
  std::vector<std::uint32_t> tile_info_;
  std::size_t lit_tiles_ = 0;  // tiles with kTileLit
  // The distinct greys of the field's cells, and per grey whether this frame's BlobBound
  // excludes the uncoloured coating on it (reflectance_for_blobs()).
  std::vector<std::uint8_t> greys_present_;
  mutable std::array<std::uint8_t, 256> skip_grey_{};
  std::vector<std::uint8_t> seen_;  // 1 if the cell was mirrored after an exposure
  std::size_t seen_count_ = 0;
  std::vector<Rgb> table_;
  // reflectance()'s scratch: (point, slot) of the points on lit tiles.
  mutable std::vector<std::array<std::uint32_t, 2>> lit_points_;
  // ... and the first points of the 4-point blocks the AVX2 pass left to the portable one.
  mutable std::vector<std::uint32_t> blocks_left_;
};

}  // namespace habanero::optics
