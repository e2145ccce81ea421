#pragma once
// `habanero calibrate photochromic|motion`: read calibration data, fit, write a model file the
// simulator loads and a report directory (docs/calibration.md).
//
//   habanero calibrate photochromic --data SPOTS.csv --out MATERIAL.xml --report DIR
//   habanero calibrate photochromic --video FLOOR.mp4 --regions REGIONS.csv --data EXPOSURE.csv
//                                   --out MATERIAL.xml --report DIR
//   habanero calibrate motion --data TRACKING.csv [--robot epuck.xml] --out EPUCK.xml
//                             --report DIR
//
// Every input is read and checked before anything is written: bad data or options throw
// (core::UsageError, core::ModelError with file:line) and leave no output behind.
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/fit_motion.h"
#include "calibration/fit_photochromic.h"
#include "calibration/floor_data.h"

namespace habanero::calibration {

struct CalibrateOptions {
  enum class Kind { kPhotochromic, kMotion };
  Kind kind = Kind::kPhotochromic;

  /// Spot table or tracking log; with `video`, the UV exposure log.
  std::filesystem::path data;
  /// Floor video (photochromic only); needs `regions`, and `data` is then the exposure log.
  std::filesystem::path video;
  /// Regions file of the video: spot,x,y,w,h in pixels.
  std::filesystem::path regions;
  /// Model file to write (a <material> or an <epuck> document).
  std::filesystem::path out;
  /// Report directory (created); empty: no report.
  std::filesystem::path report_dir;

  /// Folder of the default model files.
  std::filesystem::path models_dir = HABANERO_MODELS_DIR;
  /// Photochromic: prior material (starting values, values not fitted); empty: floor/phormica.xml.
  std::filesystem::path prior_material;
  /// Motion: robot model the commands refer to and the output is based on; empty: epuck.xml.
  std::filesystem::path robot_model;
  /// For pwm + distance columns: UV module file (empty: optics/uv-ring.xml) and LED id.
  std::filesystem::path uv_module;
  int led_id = 1;
  /// Name of the written material; empty: the output file's stem.
  std::string material_name;
  /// Replace an existing `out` and an existing non-empty `report_dir` (which is then replaced
  /// as a whole: no picture of an older report stays beside the new ones). Without it both are
  /// refused before any fit.
  bool force = false;

  VideoOptions video_options;
  PhotochromicFitOptions photochromic;
  MotionFitOptions motion;

  /// Every rule broken, as "field = value: rule"; empty if usable.
  std::vector<std::string> validate() const;
};

/// Runs the calibration. Prints the brief report to stdout, warnings (ill-conditioned fit, no
/// convergence) to stderr; returns 0. Throws core::UsageError / core::ModelError on bad input,
/// before writing anything.
int run_calibrate(const CalibrateOptions& options);

}  // namespace habanero::calibration
