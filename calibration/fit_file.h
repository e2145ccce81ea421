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

#include "calibration/estimation.h"

namespace habanero::calibration {

/// `kind`: "photochromic" or "motion"; `root`: the model file's root element ("material",
/// "epuck"), which prefixes every parameter's path. Only fitted parameters are listed. Written
/// atomically.
void write_fit_file(const std::filesystem::path& path, const FitSummary& summary,
                    const std::string& kind, const std::string& root,
                    const std::filesystem::path& model_file);

/// M.xml -> M.xml.fit.json
std::filesystem::path fit_file_of(const std::filesystem::path& model_file);

}  // namespace habanero::calibration
