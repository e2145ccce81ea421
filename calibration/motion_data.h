#pragma once
// Robot tracking logs (docs/sources.md §6 (c)): poses of robots over time from an external tracker,
// with the wheel speeds the controller commanded. docs/calibration.md documents the format.
//
// A row's commanded speeds hold from its time until the robot's next row (the controller's
// command is piecewise constant); speeds are what the robot's software asked for, in m/s at
// the rim of a wheel of the robot model's nominal radius (steps/s × 2π r / 1000).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/csv.h"

namespace habanero::calibration {

struct TrackedPose {
  double time = 0.0;           ///< s
  double x = 0.0;              ///< m, tracker frame
  double y = 0.0;              ///< m
  double yaw = 0.0;            ///< rad, counter-clockwise from the tracker's x axis
  double command_left = 0.0;   ///< commanded left wheel speed from this row on, m/s
  double command_right = 0.0;  ///< commanded right wheel speed, m/s
  int line = 0;                ///< line of the table
};

struct TrackedRobot {
  std::string name;
  std::vector<TrackedPose> poses;  ///< strictly increasing time
};

struct TrackingData {
  std::string description;
  std::vector<std::string> sources;
  std::uint64_t hash = 0;  ///< FNV-1a 64 of the file's bytes
  std::vector<TrackedRobot> robots;
  std::size_t pose_count() const;
};

/// What a reader of tracking logs needs: a motion fit needs the commanded speeds and the
/// headings and 3 poses per robot; scoring a run (`habanero score`) needs positions only.
struct TrackingNeeds {
  bool commands = true;  ///< v_left, v_right required (else optional, 0 when absent)
  bool yaw = true;       ///< yaw required (else optional, 0 when absent)
  std::size_t min_poses = 3;
  const char* purpose = "a fit";  ///< for the message on too few poses
};

/// Throws core::ModelError listing every problem with file:line.
TrackingData parse_tracking_table(const CsvTable& table, const TrackingNeeds& needs = {});
TrackingData load_tracking_table(const std::filesystem::path& path, const TrackingNeeds& needs = {});

}  // namespace habanero::calibration
