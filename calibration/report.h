#pragma once
// The report directory of a calibration: summary.txt (the brief one-line report, then the full
// report), fit.csv (every value with the model's prediction and residual) and PNG plots of data
// against model and of the residuals. Files are written atomically; the directory is created.
#include <filesystem>

#include "calibration/fit_motion.h"
#include "calibration/fit_photochromic.h"

namespace habanero::calibration {

/// summary.txt, fit.csv, spot-<name>.png per spot. Throws core::UsageError on I/O failure.
void write_photochromic_report(const std::filesystem::path& directory, const PhotochromicFit& fit);
/// summary.txt, fit.csv, robot-<name>.png (x, y, heading over time and residuals) and
/// robot-<name>-path.png per robot.
void write_motion_report(const std::filesystem::path& directory, const MotionFit& fit);

/// A spot or robot name made safe as part of a file name.
std::string file_stem(const std::string& name);

}  // namespace habanero::calibration
