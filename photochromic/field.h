#pragma once
// The photochromic floor: a grid of cells, each with the state of its two pigment populations,
// advanced exactly (kinetics.h) only where UV falls and evaluated exactly at read time elsewhere
// (dark decay is a closed form from the last update), so no cell is ever stepped while dark.
//
// Storage is sparse: 8 × 8-cell blocks, allocated on a cell's first UV exposure, found through a
// hash of block coordinates. Memory and time grow with the cells that received UV, not with the
// arena area, and cells that have faded back to white can be released (set_release). A cell
// never exposed (or released) is white and fresh at every time.
//
// Time: each cell keeps the time of its last update; exposures of a cell must come in time order
// and reads must not look before a cell's last update (std::invalid_argument otherwise). Several
// sources lighting a cell over the same interval must be summed first (the batch expose() does
// this), because the kinetics is non-linear in the dose.
//
// Const methods do not mutate anything, so many readers (cameras, ground sensors) may query the
// field concurrently while nobody exposes it.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "photochromic/kinetics.h"
#include "photochromic/material.h"

namespace habanero::photochromic {

/// Column and row of a cell; (0, 0) is the cell at (x_min, y_min).
struct CellIndex {
  int ix = 0;
  int iy = 0;
  friend bool operator==(const CellIndex&, const CellIndex&) = default;
};

/// UV dose received by one cell over an exposure interval, J/m^2.
struct CellDose {
  CellIndex cell;
  double dose = 0.0;
};

/// State of one cell at its last update.
struct CellState {
  std::array<PopulationState, kPopulations> population{};
  double time = 0.0;  ///< time of the last update, s
};

class PhotochromicField {
 public:
  /// A field over [x_min, x_max] × [y_min, y_max] (metres) of square cells of side `cell_size`
  /// (metres); the last column and row extend past x_max, y_max when the size does not divide
  /// the rectangle. Throws std::invalid_argument on a bad rectangle or material.
  PhotochromicField(const PhotochromicMaterial& material, double x_min, double x_max, double y_min,
                    double y_max, double cell_size);

  const PhotochromicMaterial& material() const { return material_; }

  // Geometry.
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  double cell_size() const { return cell_size_; }
  bool contains(CellIndex cell) const {
    return cell.ix >= 0 && cell.iy >= 0 && cell.ix < columns_ && cell.iy < rows_;
  }
  /// The cell containing point p (metres), if p is on the field.
  std::optional<CellIndex> cell_at(const Eigen::Vector2d& p) const;
  /// Centre of a cell, metres.
  Eigen::Vector2d cell_centre(CellIndex cell) const;

  // Exposure.
  /// Constant irradiance `irradiance` (W/m^2, >= 0) on `cell` from t_begin to t_end (s,
  /// t_begin <= t_end, t_begin >= the cell's last update). Zero irradiance changes nothing.
  void expose(CellIndex cell, double irradiance, double t_begin, double t_end);
  /// Doses (J/m^2) delivered over [t_begin, t_end] (t_end > t_begin), each at constant
  /// irradiance dose / (t_end − t_begin); doses to the same cell are summed first. The batch is
  /// checked before anything is applied: on error the field is unchanged. A cell's doses are
  /// summed in ascending order, so the result does not depend on the order of `doses` (cells are
  /// independent of each other: a batch naming each cell once is applied in its own order, one
  /// naming some cell twice in raster order).
  void expose(std::span<const CellDose> doses, double t_begin, double t_end);

  // Reading.
  /// Coloured fraction x ∈ [0, 1] of the cell's pigment at time t (t >= last update).
  double coloured_fraction(CellIndex cell, double t) const;
  /// Coloured fraction held by each population at time t.
  std::array<double, kPopulations> population_fractions(CellIndex cell, double t) const;
  /// True if the cell has received UV (it is stored; others are white and fresh).
  bool touched(CellIndex cell) const { return contains(cell) && find(cell) != nullptr; }
  /// Pigment still able to colour (1 when fresh; less after fatigue).
  double colourable_fraction(CellIndex cell) const;

  // Eager updating.
  /// Brings every touched cell's stored state to time t (t >= every cell's last update). Reads
  /// are unchanged by it (within rounding): it is the reference the lazy scheme is tested
  /// against, and what a change of temperature needs.
  void settle(double t);
  /// The floor's temperature becomes `kelvin` from time t on (settles the field at t first, so
  /// the rates before t keep applying to the time before t). Requires Arrhenius in the material.
  void set_temperature(double kelvin, double t);
  double temperature() const { return temperature_; }
  /// Current thermal fading rate of population p, 1/s.
  double fading_rate(Population p) const { return fading_rate_[static_cast<int>(p)]; }

  /// Calls f(CellIndex, const CellState&) for every cell the last batch expose() updated (each
  /// once, in the order the batch applied them; see expose()), with its state at that
  /// exposure's end: what a mirror of the field re-reads after a batch, without a look-up per
  /// cell. Calls nothing (and
  /// last_batch_applied() is false) once anything else changed the field: a single-cell
  /// expose(), settle(), set_temperature(), or a batch that failed its checks.
  bool last_batch_applied() const { return last_batch_applied_; }
  template <typename F>
  void for_each_last_exposed(F&& f) const {
    if (!last_batch_applied_) return;
    for (const Pending& p : pending_) f(p.cell, blocks_[p.block].cells[slot(p.cell)]);
  }

  // Releasing faded cells.
  /// From now on release_faded() frees every cell whose coloured fraction has been at most
  /// `white_fraction` in each population since its last update, at most every `interval`
  /// seconds of field time: the cell is forgotten (touched() false, its block freed once empty
  /// and reused), so it reads as fresh white pigment again — a change in x of at most
  /// white_fraction per population. A cell is released only once its age since its last update
  /// is at least max_p ln(colourable_p / white_fraction) / k_p, a bound that holds whatever its
  /// dose (x_p <= colourable_p), so the test costs a comparison per cell. Cells that lost
  /// colourability to fatigue are never released (forgetting them would undo the fatigue).
  /// white_fraction 0 (the default) releases nothing. Throws std::invalid_argument unless
  /// 0 <= white_fraction <= 0.01 and interval > 0 (both finite).
  void set_release(double white_fraction, double interval);
  double white_fraction() const { return white_fraction_; }
  double release_interval() const { return release_interval_; }
  /// Releases the faded cells (see set_release) if `interval` has passed since the last pass
  /// (the first call passes), t >= every cell's last update; returns the cells released by this
  /// call (valid until the next call), in for_each_touched's order. Deterministic for a given
  /// history of exposures and calls. Anything released ends last_batch_applied().
  std::span<const CellIndex> release_faded(double t);
  /// Age since the last update from which a cell is released at the current rates, seconds
  /// (infinite when nothing is released).
  double release_age() const;
  /// Cells released so far.
  std::size_t released_cells() const { return released_total_; }

  // Bookkeeping.
  /// Number of cells that have received UV (and have not been released since).
  std::size_t touched_cells() const { return touched_; }
  /// Estimate of the heap memory held by the field, bytes.
  std::size_t storage_bytes() const;
  /// Calls f(CellIndex) for every touched cell, block by block in the order of their storage
  /// slots (allocation order; a released block's slot is reused by the next new block) and row
  /// by row inside a block: deterministic for a given history of exposures and releases.
  template <typename F>
  void for_each_touched(F&& f) const {
    for (const Block& block : blocks_) {
      for (int k = 0; k < kBlockCells; ++k) {
        if ((block.touched >> k) & 1u) {
          f(CellIndex{block.origin.ix + (k & (kBlockSide - 1)),
                      block.origin.iy + (k >> kBlockShift)});
        }
      }
    }
  }

 private:
  static constexpr int kBlockShift = 3;
  static constexpr int kBlockSide = 1 << kBlockShift;
  static constexpr int kBlockCells = kBlockSide * kBlockSide;
  static constexpr std::size_t kBlockCache = 32;  // lines of the batch's block cache (power of 2)
  struct Block {
    CellIndex origin;           // first cell of the block
    std::uint64_t touched = 0;  // bit k: cell k has received UV
    std::uint64_t named = 0;    // bit k: cell k is named by the batch numbered `batch`
    std::uint32_t batch = 0;
    std::array<CellState, kBlockCells> cells{};
  };

  static std::uint64_t block_key(CellIndex cell) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cell.iy >> kBlockShift)) << 32) |
           static_cast<std::uint32_t>(cell.ix >> kBlockShift);
  }
  static int slot(CellIndex cell) {
    return ((cell.iy & (kBlockSide - 1)) << kBlockShift) | (cell.ix & (kBlockSide - 1));
  }
  // The stored state of a touched cell, nullptr if the cell never received UV.
  const CellState* find(CellIndex cell) const;
  // The stored state of a cell, initialised fresh at time t if this is its first exposure.
  CellState& touch(CellIndex cell, double t);
  // The index in blocks_ of the cell's block, allocated if new.
  std::uint32_t block_index(CellIndex cell);
  // touch() within the cell's block.
  CellState& touch_in(Block& block, CellIndex cell, double t);
  // Throw std::out_of_range / std::invalid_argument; inline tests, the throws out of line.
  void check_cell(CellIndex cell) const {
    if (!contains(cell)) [[unlikely]]
      throw_cell_outside(cell);
  }
  void check_read_time(const CellState& state, double t) const {
    if (!(t >= state.time) || !std::isfinite(t)) [[unlikely]]
      throw_read_time(state, t);
  }
  [[noreturn]] void throw_cell_outside(CellIndex cell) const;
  [[noreturn]] void throw_read_time(const CellState& state, double t) const;
  // −expm1(−k_p duration) per population: advance()'s per-batch constants.
  std::array<double, kPopulations> dark_rises(double duration) const;
  // Brings the cell's state from its last update to t_begin in the dark (nothing if no time
  // passed): the exact decay, in place.
  void dark_piece(CellState& state, double t_begin) const;
  // rise_uv: rise(k_uv (t_end − t_begin)), the cell's own photo-colouring rise (used without
  // fatigue).
  void advance(CellState& state, double k_uv, double rise_uv, double t_begin, double t_end,
               const std::array<double, kPopulations>& dark_rise);  // a validated exposure
  void update_rates();
  // Sorts pending_ by (order, dose).
  void sort_pending();

  PhotochromicMaterial material_;
  double x_min_;  // metres
  double x_max_;
  double y_min_;
  double y_max_;
  double cell_size_;
  int columns_ = 0;
  int rows_ = 0;
  double temperature_;
  std::array<double, kPopulations> fading_rate_{};  // 1/s at temperature_
  std::array<double, kPopulations> share_{};
  std::vector<Block> blocks_;
  std::unordered_map<std::uint64_t, std::uint32_t> block_of_;  // block key → index in blocks_
  std::size_t touched_ = 0;
  double latest_update_ = -std::numeric_limits<double>::infinity();  // max of the cells' times
  // Scratch of the batch expose(), kept between calls to avoid reallocating every sub-step.
  struct Pending {
    std::uint64_t order;  // row and column: the raster order
    CellIndex cell;
    double dose;
    std::uint32_t block = 0;  // index in blocks_, once applied
  };
  std::vector<Pending> pending_;
  std::vector<Pending> merge_scratch_;
  std::vector<double> rise_scratch_;  // the batch's k_uv, k_uv Δt and rises
  std::vector<std::size_t> runs_;     // starts of the sorted runs of pending_, then its size
  bool last_batch_applied_ = false;   // pending_ holds the cells the last batch updated
  std::uint32_t batch_number_ = 0;    // batches applied (mod 2^32, never 0 once one was)
  // Release of faded cells (set_release).
  double white_fraction_ = 0.0;
  double release_interval_ = 10.0;  // s
  double next_release_ = -std::numeric_limits<double>::infinity();
  std::vector<std::uint32_t> free_blocks_;  // slots of blocks_ whose cells were all released
  std::vector<CellIndex> released_;         // the last release_faded()'s cells
  std::size_t released_total_ = 0;
};

// Appearance (docs/sources.md §3).

/// Reflectance (R, G, B) of the coating at coloured fraction x: R_c = R_white,c · 10^(−2 D_c),
/// D_c = density_c · x (Beer–Lambert, light crossing the coating twice).
Eigen::Vector3d reflectance(const PhotochromicMaterial& material, double coloured_fraction);
/// Relative drop of the green reflectance from the white floor's, 1 − 10^(−2 density_g x).
double green_drop(const PhotochromicMaterial& material, double coloured_fraction);
/// True if the camera sees magenta: green_drop > detection_green_drop.
bool detectable(const PhotochromicMaterial& material, double coloured_fraction);
/// The coloured fraction at which the green drop equals the detection threshold,
/// −log10(1 − threshold) / (2 density_g).
double detection_fraction(const PhotochromicMaterial& material);

}  // namespace habanero::photochromic
