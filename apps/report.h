#pragma once
// `habanero report`: the paper's statistics and figures from the CSVs of `evaluate` and `gap`
// (docs/report.md). Per mission a box plot with notches, a thin box for the design model and a
// thick one for reality (Fig. 5a-d), and paired Wilcoxon tests; across missions the Friedman
// rank-sum test with each method's average rank and its 95 % interval (Fig. 5e).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace habanero::app {

struct ReportOptions {
  /// evaluate CSVs of the design model and of "reality" (another profile, a pseudo-reality,
  /// scored real runs): rows label, seed, score, cost, mission.
  std::vector<std::filesystem::path> design, reality;
  /// gap study folders (or their gap.csv): model "design" is the design model, every other
  /// model is reality (a seed's value: the mean over the realities on that seed).
  std::vector<std::filesystem::path> gaps;
  std::filesystem::path out;
  /// Replace the files of an existing output folder.
  bool force = false;
};

/// Writes OUT/<mission>.png and .svg, OUT/ranks.png and .svg (two methods or more in every
/// mission), OUT/tests.csv, OUT/report.md and OUT/report.json (also returned). Throws
/// core::UsageError / core::ModelError naming the file and line of bad input.
nlohmann::json run_report(const ReportOptions& options);

}  // namespace habanero::app
