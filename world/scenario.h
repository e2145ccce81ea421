#pragma once
// A scenario (mission file without its objective, which the automode layer adds): which arena,
// how many robots for how long by default, and where they start.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/pose.h"
#include "core/random.h"
#include "world/arena.h"

namespace habanero::world {

/// Planar pose: position in metres, yaw in radians (counter-clockwise from +x).
using Pose2 = core::Pose2;

struct StartRegion {
  /// kEllipse, kRectangle: uniform inside. kRing: the original loop functions' formula for
  /// AGGREGATION and STOP, a jittered elliptical ring: a, b ~ U(lo, 1) swapped so that a <= b
  /// (lo = -1 for the full ring, 0 for its lower half), c, d ~ U(-1, 1), theta = -pi a / b,
  /// position = centre + (jitter_x c + half_x cos theta, jitter_y d + half_y sin theta). The
  /// angle is not uniform (a / b is heavy-tailed).
  enum class Shape { kEllipse, kRectangle, kRing } shape = Shape::kEllipse;
  /// Centre and half-extents (semi-axes of the ellipse or ring, half sides of the rectangle),
  /// metres.
  double x = 0.0, y = 0.0, half_x = 0.0, half_y = 0.0;
  /// kRing: half-widths of the uniform jitter around the ring, metres; whether only the lower
  /// half (theta in [-pi, 0]) is drawn.
  double jitter_x = 0.0, jitter_y = 0.0;
  bool lower_half = false;
  /// Random yaw in [-pi, pi) when true, else `yaw`.
  bool random_yaw = true;
  double yaw = 0.0;
  /// Minimum distance between two robots' centres at the start, metres.
  double min_separation = 0.08;
  /// kRectangle, for a profile that starts robots where ARGoS3 does (world/argos_start.h): the
  /// order the original loop functions draw the coordinates in: x then y, each uniform in its
  /// interval (DECISION MAKING), or y then x as y_min + 2 half_y U(0, 1), x + half_x U(-1, 1)
  /// (RENDEZVOUS POINT). Same distribution either way.
  enum class ArgosDraws { kXThenY, kYThenX } argos_draws = ArgosDraws::kXThenY;
  /// Line of <start> in its file, for messages (0 when built by hand).
  int line = 0;
};

struct ScenarioModel {
  std::string name;
  std::filesystem::path arena_file;
  int robots = 1;
  /// Run length, seconds.
  double duration = 10.0;
  StartRegion start;
};

/// Reads the scenario part of a mission file's root element (<arena>, <run>, <start>); the
/// arena path is resolved against the folder of `file`. The caller owns the reader (and reads
/// the rest of the mission: objective, lights) and calls finish().
ScenarioModel read_scenario(const core::ModelNode& root, const std::string& file);

/// Start poses for `n` robots drawn uniformly in the region, rejecting overlaps and, when
/// `allowed` is given, poses it refuses (a robot inside a wall). Throws UsageError if the
/// robots do not fit after many attempts.
std::vector<Pose2> place_robots(const StartRegion& region, int n, core::RandomStream& random,
                                const std::function<bool(const Pose2&)>& allowed = {});

/// True if a disc of `radius` (m) centred at (x, y) overlaps the footprint of box `b`.
bool disc_overlaps_box(const BoxSpec& b, double x, double y, double radius);

/// Why a robot, a disc of `radius` and `height` (m) standing on the floor, cannot start at
/// `pose` in `arena`: its centre is not a finite point, its disc leaves the floor's extent, or
/// it overlaps a box or cylinder reaching below `height`. Empty when it can.
std::string start_pose_problem(const ArenaModel& arena, double radius, double height,
                               const Pose2& pose);

/// Why robots of `radius` drawn in `region` could leave the floor's extent (the region's
/// bounding box grown by the radius is not inside it). Empty when they cannot.
std::string start_region_problem(const ArenaModel& arena, const StartRegion& region, double radius);

}  // namespace habanero::world
