#pragma once
// The swept UV dose: what a moving robot's footprint deposits on the floor field during one
// physics sub-step (docs/architecture.md, "The tick", step 2; docs/sources.md §4: the robot moves several
// centimetres per control step, so the dose is integrated along the path, not stamped).
//
// Over a sub-step of length dt the planar pose is interpolated linearly (x, y and yaw, the yaw
// along the shorter way round), the path is sampled at the midpoints of N equal intervals, and
// each sample deposits kernel irradiance × dt / N. N is the smallest count for which no kernel
// cell moves more than half a floor cell between samples, so a moving robot's trail has no
// ripples, let alone gaps (the midpoint rule's error is that of a half-cell blur).
//
// Resampling: a kernel cell's centre lands between four floor cell centres and its dose is
// shared among them with bilinear weights. The weights of each sample sum to one, so the energy
// deposited (Σ dose × cell area) is exactly the kernel's floor power × dt, up to rounding and
// the cells that fall off the field; the cost is a half-cell blur.
//
// The doses of one sweep are summed per cell in a scratch grid over the swept box (held by the
// sweeper and reused: no allocation in steady state), so each floor cell appears once per sweep
// (a path longer than the kernel, a pose jump, goes through the scratch grid in kernel-sized
// pieces, and a cell may then appear once per piece).
#include <cstddef>
#include <span>
#include <cstdint>
#include <vector>

#include "core/pose.h"
#include "optics/uv_footprint.h"
#include "photochromic/field.h"

namespace habanero::optics {

/// Position and heading of a robot on the floor: the point under the midpoint of its wheel
/// axle (metres, world frame) and the angle of its x axis from the world x axis (radians).
using PlanarPose = core::Pose2;

/// The geometry of a floor field's grid: cell (ix, iy) spans [x_min + ix c, x_min + (ix+1) c) ×
/// [y_min + iy c, y_min + (iy+1) c).
struct FloorGrid {
  double x_min = 0.0;      ///< m
  double y_min = 0.0;      ///< m
  double cell_size = 0.0;  ///< c, m
  int columns = 0;
  int rows = 0;

  /// The grid of `field` (the same cells as its cell_at()).
  static FloorGrid of(const photochromic::PhotochromicField& field);
};

/// Holds the scratch memory of the sweeps: not thread-safe, one per thread (or per simulation).
class UvDoseSweep {
 public:
  /// Appends to `doses` the UV dose (J/m^2) that `kernel` deposits while the robot moves from
  /// `start` to `end` over `dt` seconds, one entry per floor cell reached (cells off the grid
  /// are dropped). `doses` is not cleared: a caller collects every robot of a sub-step and
  /// passes the lot to PhotochromicField::expose(doses, t, t + dt). Throws
  /// std::invalid_argument if the kernel's cell size is not the grid's, on a non-finite pose, a
  /// negative or non-finite dt, or a path needing more than a million samples (kilometres).
  void sweep(const UvKernel& kernel, const PlanarPose& start, const PlanarPose& end, double dt,
             const FloorGrid& grid, std::vector<photochromic::CellDose>& doses);

  /// The same along a path through `poses` (at least 2), each leg lasting `dt_per_leg` seconds:
  /// the sub-steps of one control step swept at once, so a floor cell reached by several legs
  /// appears once (the field then sums fewer doses). Every leg gets the sample count of the
  /// longest one, so all samples weigh the same.
  void sweep_path(const UvKernel& kernel, std::span<const PlanarPose> poses, double dt_per_leg,
                  const FloorGrid& grid, std::vector<photochromic::CellDose>& doses);
  /// Path samples the last sweep used.
  int last_samples() const { return last_samples_; }

 private:
  struct Sample {
    double u;  // robot origin, floor-cell units, centre of cell 0 at 0
    double v;
    double cos_yaw;
    double sin_yaw;
  };
  // Deposits samples [first, last) through one scratch box and appends its cells.
  void deposit(const UvKernel& kernel, std::size_t first, std::size_t last, double weight,
               const FloorGrid& grid, std::vector<photochromic::CellDose>& doses);

  std::vector<Sample> samples_;
  std::vector<float> scratch_;        // dose per cell of the swept box; all zero between sweeps
  std::vector<std::int32_t> target_;  // per kernel cell: scratch index of its lower-left cell
  std::vector<float> weights_;        // per kernel cell: its four bilinear doses
  int last_samples_ = 0;
};

}  // namespace habanero::optics
