#pragma once
// The abstract profile's pheromone: the original's grid of virtual floor LEDs (docs/original.md
// §6). A cell is magenta until its expiry step; a laying robot stamps the cells whose centres
// lie within a radius of its centre. Shared by the abstract simulation and by replays of its
// recordings (apps/replay.cpp), so both colour the same cells.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "world/arena.h"

namespace habanero::automode {

/// Index range [first, last] of the cells (pitch `pitch`, `n` of them from `origin`) whose
/// centres lie within `half` of `c`; first > last when none.
inline std::pair<int, int> cells_within(double c, double half, double origin, double pitch, int n) {
  // Clamped before the conversion so that a robot far off the floor cannot overflow an int.
  const double lo =
      std::clamp(std::ceil((c - half - origin) / pitch - 0.5), -1.0, static_cast<double>(n));
  const double hi =
      std::clamp(std::floor((c + half - origin) / pitch - 0.5), -1.0, static_cast<double>(n));
  return {std::max(0, static_cast<int>(lo)), std::min(n - 1, static_cast<int>(hi))};
}

struct PheromoneGrid {
  double x0 = 0.0, y0 = 0.0, pitch = 0.03;
  int nx = 0, ny = 0;
  std::vector<long> expiry;  ///< per cell (row-major from (x0, y0)): magenta while > the step

  /// The arena's grid of virtual floor LEDs (world::PheromoneGridSpec, the original's), else
  /// the grid over the floor's extent.
  static PheromoneGrid of(const world::ArenaModel& arena, double pitch) {
    if (!arena.pheromone_grid) return over(arena, pitch);
    const auto& spec = *arena.pheromone_grid;
    PheromoneGrid g;
    g.pitch = pitch;
    g.x0 = spec.x - 0.5 * pitch;
    g.y0 = spec.y - 0.5 * pitch;
    g.nx = spec.columns;
    g.ny = spec.rows;
    g.expiry.assign(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny), 0);
    return g;
  }
  /// The grid over the arena floor's extent; the last row and column may overhang it.
  static PheromoneGrid over(const world::ArenaModel& arena, double pitch) {
    PheromoneGrid g;
    g.pitch = pitch;
    g.x0 = arena.floor_x_min;
    g.y0 = arena.floor_y_min;
    g.nx = std::max(
        0, static_cast<int>(std::ceil((arena.floor_x_max - arena.floor_x_min) / pitch - 1e-9)));
    g.ny = std::max(
        0, static_cast<int>(std::ceil((arena.floor_y_max - arena.floor_y_min) / pitch - 1e-9)));
    g.expiry.assign(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny), 0);
    return g;
  }
  /// Every cell whose centre is within `radius` of `centre` stays magenta until step `until`.
  void stamp(const Eigen::Vector2d& centre, double radius, long until) {
    const double r2 = radius * radius;
    const auto [iy0, iy1] = cells_within(centre.y(), radius, y0, pitch, ny);
    const auto [ix0, ix1] = cells_within(centre.x(), radius, x0, pitch, nx);
    for (int iy = iy0; iy <= iy1; ++iy) {
      const double dy = y0 + (iy + 0.5) * pitch - centre.y();
      for (int ix = ix0; ix <= ix1; ++ix) {
        const double dx = x0 + (ix + 0.5) * pitch - centre.x();
        if (dx * dx + dy * dy <= r2) {
          expiry[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) +
                 static_cast<std::size_t>(ix)] = until;
        }
      }
    }
  }
  /// The cell holding p, -1 off the grid.
  int cell_of(const Eigen::Vector2d& p) const {
    const double fx = std::floor((p.x() - x0) / pitch);
    const double fy = std::floor((p.y() - y0) / pitch);
    if (!(fx >= 0 && fy >= 0 && fx < nx && fy < ny)) return -1;
    return static_cast<int>(fy) * nx + static_cast<int>(fx);
  }
  bool magenta(int cell, long step) const { return expiry[static_cast<std::size_t>(cell)] > step; }
  /// The display colour of the floor at p at `step` (pictures): magenta or the floor's grey.
  Eigen::Vector3d rgb(const world::ArenaModel& arena, const Eigen::Vector2d& p, long step) const {
    // A display colour, not a physical quantity: the abstract floor has no optics, a cell is
    // either magenta or not.
    const int cell = cell_of(p);
    if (cell >= 0 && magenta(cell, step)) return {0.8, 0.2, 0.8};
    const double g = arena.reflectance_at(p);
    return {g, g, g};
  }
};

}  // namespace habanero::automode
