#pragma once
// The fit file: what a calibration estimated, machine-readable, beside the model file it wrote
// (`calibrate ... --out M.xml` writes M.xml.fit.json). The fitted parameters on the fit's own
// scale (logarithms of positive values, logits of fractions) with their covariance, so that a
// perturbation file can draw models from the calibration's uncertainty (docs/perturbations.md).
//
//   {"format": "habanero-fit-1", "kind": "photochromic", "model": "material",
//    "model_file": "/abs/M.xml", "confidence": 0.95, "covariance_available": true,
//    "parameters": [{"name": "fading.fast_rate", "path": "material.fading.fast_rate",
//                    "transform": "log", "internal": -1.6, "value": 0.2,
//                    "standard_error": 0.01, "unit": "1/s"}, ...],
//    "covariance": [[...], ...]}          (internal scale, parameters' order)
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/estimation.h"

namespace habanero::calibration {

/// One unit's own fit (a robot of a motion log): its estimate on the internal scale, in the
/// order of the summary's fitted parameters.
struct FitMember {
  std::string name;
  bool used = false;   ///< in the spread
  std::string reason;  ///< why not
  std::vector<double> internal;
};

/// `kind`: "photochromic" or "motion"; `root`: the model file's root element ("material",
/// "epuck"), which prefixes every parameter's path. Only fitted parameters are listed. With
/// `members` (a motion log's robots fitted one by one) the file gains
///   "robots": {"members": [{"name", "used", "reason", "internal": [...]}, ...],
///              "count": n used, "spread_available": n >= 2,
///              "mean": [...], "covariance": [[...]]}   (internal scale, sample covariance)
/// from which a perturbation file draws robot-to-robot variation (<fit spread="robots">).
/// Written atomically.
void write_fit_file(const std::filesystem::path& path, const FitSummary& summary,
                    const std::string& kind, const std::string& root,
                    const std::filesystem::path& model_file,
                    const std::vector<FitMember>& members = {});

/// M.xml -> M.xml.fit.json
std::filesystem::path fit_file_of(const std::filesystem::path& model_file);

}  // namespace habanero::calibration
