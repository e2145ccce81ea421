#pragma once
// The one planar pose of the code base: a robot (or a viewer) on the floor.

namespace habanero::core {

/// Position in metres (world frame) and heading in radians, counter-clockwise from the world x
/// axis. For a robot the position is the point under the midpoint of its wheel axle.
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

}  // namespace habanero::core
