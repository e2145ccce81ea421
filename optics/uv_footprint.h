#pragma once
// The UV footprint: the irradiance the module's lit LEDs put on the floor, as a kernel of cells
// in the robot's heading frame, ray-traced with occlusion by the robot's own body and wheels
// (docs/architecture.md, "Footprint"; docs/sources.md §4).
//
// Frames. Robot frame: x forward, y left, z up, origin on the floor under the midpoint of the
// wheel axle. Heading frame: the robot frame with the tilt removed (the floor is z = 0, x is
// the robot's heading projected on the floor); the swept dose (optics/uv_dose.h) places it on
// the floor with the robot's planar pose. Kernel cell (i, j) spans [i c, (i+1) c) × [j c, (j+1) c)
// of the heading frame, c the floor field's cell size, so a kernel is resampled onto the field
// by a rotation and a translation only.
//
// Tilt. The robot's orientation is R = Rz(yaw) Ry(pitch) Rx(roll) (ZYX Euler angles, as a body
// rotation matrix decomposes): positive pitch lowers the front, positive roll raises the left
// side. A pitching robot rotates about its wheels' contact line (the robot-frame y axis); a
// rolling robot rests on its lower wheel, so roll turns it about that wheel's contact point
// (0, ∓separation/2, 0). Both keep the robot on the floor, which is what sets the LEDs' height.
//
// Tracing. The cell value is the mean irradiance over S × S sub-cell sample points (S =
// UvModuleModel::supersampling); a sample point receives an LED's light unless the segment from
// the LED to it crosses the body cylinder or a wheel. Cells below the model's relative_cutoff
// of the brightest LED's peak I₀/h² are dropped; which cells can exceed it is bounded per LED
// from its beam pattern, so no cell above the cutoff is missed.
//
// Cache. kernel(mode, pitch, roll) quantises the tilt to tilt_step bins and traces each bin once
// (at the bin's centre, so the result does not depend on the order of calls). The level kernels
// are traced at construction. A UvFootprint is not thread-safe: use one per simulation.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "core/uv_trail.h"
#include "optics/uv_module.h"

namespace habanero::optics {

/// Which LEDs are lit (docs/original.md §1: `phe` 0, 1, 2 → none, 3 LEDs, 9 LEDs).
using UvMode = core::UvTrail;  // core/uv_trail.h

/// The parts of the robot that shade its own UV footprint, robot frame (metres). Taken from the
/// robot model by the caller (robots/epuck), so this module depends on no physics engine.
struct RobotOccluder {
  /// Radius of the upright body cylinder about the z axis, m.
  double body_radius = 0.0;
  /// Heights of the body cylinder's underside and top above the floor, m (bottom < top).
  double body_bottom = 0.0;
  double body_top = 0.0;
  /// Wheel radius, m; the wheels are cylinders about the y axis, centred at
  /// (0, ±wheel_separation/2, wheel_radius), touching the floor.
  double wheel_radius = 0.0;
  /// Distance between the wheels' mid-planes, m.
  double wheel_separation = 0.0;
  /// Tyre width, m; 0 models each wheel as a disc in its mid-plane.
  double wheel_width = 0.0;
  /// False: light passes through the robot (tests against the bare radiometry; what-if runs).
  /// The wheel geometry still sets the roll pivot.
  bool enabled = true;
};

/// One traced footprint: compact list of cells with their irradiance, heading frame.
class UvKernel {
 public:
  UvMode mode() const { return mode_; }
  /// The tilt it was traced for, radians.
  double pitch() const { return pitch_; }
  double roll() const { return roll_; }
  /// Cell side, metres (the floor field's).
  double cell_size() const { return cell_size_; }

  /// Number of cells kept.
  std::size_t size() const { return e_.size(); }
  bool empty() const { return e_.empty(); }
  /// Column i and row j of cell k: it spans [i c, (i+1) c) × [j c, (j+1) c), metres.
  int column(std::size_t k) const { return column_[k]; }
  int row(std::size_t k) const { return row_[k]; }
  /// Mean irradiance over cell k, W/m^2.
  double irradiance(std::size_t k) const { return e_[k]; }
  /// Mean irradiance over cell (i, j), W/m^2; 0 for a dropped cell.
  double irradiance_at(int i, int j) const;

  /// Largest cell irradiance, W/m^2.
  double peak_irradiance() const { return peak_; }
  /// Radiant power reaching the floor in the kept cells, Σ E c², watts.
  double floor_power() const { return floor_power_; }
  /// Largest distance of a kept cell's centre from the robot-frame origin, metres.
  double reach() const { return reach_; }
  /// Irradiance under which cells were dropped, W/m^2.
  double cutoff_irradiance() const { return cutoff_; }

  // For the swept dose: cell centres in cell units (x / c, y / c), in kept order.
  const std::vector<double>& centre_x() const { return centre_x_; }
  const std::vector<double>& centre_y() const { return centre_y_; }
  const std::vector<double>& values() const { return e_; }
  // The same in single precision for the sweep's vectorised loop, padded to a multiple of
  // kSimdBlock cells with zero-dose copies of the first cell.
  static constexpr std::size_t kSimdBlock = 8;
  const std::vector<float>& centre_x_f() const { return centre_x_f_; }
  const std::vector<float>& centre_y_f() const { return centre_y_f_; }
  const std::vector<float>& values_f() const { return e_f_; }
  /// Bounding box of the kept cells' centres, cell units.
  double min_centre_x() const { return min_cx_; }
  double max_centre_x() const { return max_cx_; }
  double min_centre_y() const { return min_cy_; }
  double max_centre_y() const { return max_cy_; }

 private:
  friend class UvFootprint;
  UvMode mode_ = UvMode::kNone;
  double pitch_ = 0.0;
  double roll_ = 0.0;
  double cell_size_ = 0.0;
  std::vector<int> column_;
  std::vector<int> row_;
  std::vector<double> e_;
  std::vector<double> centre_x_;
  std::vector<double> centre_y_;
  std::vector<float> centre_x_f_;
  std::vector<float> centre_y_f_;
  std::vector<float> e_f_;
  // Dense copy over the kept cells' index box, for irradiance_at().
  int first_column_ = 0;
  int first_row_ = 0;
  int columns_ = 0;
  int rows_ = 0;
  std::vector<double> dense_;
  double peak_ = 0.0;
  double floor_power_ = 0.0;
  double reach_ = 0.0;
  double cutoff_ = 0.0;
  double min_cx_ = 0.0, max_cx_ = 0.0, min_cy_ = 0.0, max_cy_ = 0.0;
};

class UvFootprint {
 public:
  /// Traces the level kernels of both modes. `cell_size`: the floor field's cell, metres (> 0).
  /// Throws core::ModelError if an LED sits inside the body or a wheel (its light would never
  /// leave the robot), std::invalid_argument on a bad occluder or cell size.
  UvFootprint(UvModuleModel model, const RobotOccluder& robot, double cell_size);

  const UvModuleModel& model() const { return model_; }
  const RobotOccluder& robot() const { return robot_; }
  double cell_size() const { return cell_size_; }

  /// The kernel traced at construction for the level robot.
  const UvKernel& level(UvMode mode) const { return *level_[static_cast<int>(mode)]; }
  /// The kernel for the robot tilted by `pitch`, `roll` (radians, |angle| <= π), traced at the
  /// centre of the angles' tilt_step bin, from the cache if that bin was traced before. Throws
  /// std::invalid_argument on a non-finite or out-of-range angle.
  std::shared_ptr<const UvKernel> kernel(UvMode mode, double pitch, double roll);
  /// Traces the kernel at exactly this tilt, bypassing the cache.
  UvKernel trace(UvMode mode, double pitch, double roll) const;

  /// Kernels traced by kernel() since construction (the level ones not counted).
  std::size_t traces() const { return traces_; }
  /// Tilted kernels held by the cache.
  std::size_t cached() const { return cache_.size(); }

 private:
  struct Entry {
    std::shared_ptr<const UvKernel> kernel;
    std::uint64_t last_use = 0;
  };
  const std::vector<int>& lit(UvMode mode) const;

  UvModuleModel model_;
  RobotOccluder robot_;
  double cell_size_;
  std::shared_ptr<const UvKernel> level_[3];
  std::unordered_map<std::uint64_t, Entry> cache_;
  std::uint64_t clock_ = 0;
  std::size_t traces_ = 0;
};

}  // namespace habanero::optics
