#pragma once
// Perturbation files (models/perturbations/*.xml, docs/perturbations.md): which model
// parameters a reality-gap study varies, and how. Each <perturb> entry names a parameter by its
// `--set` path and a distribution; a draw is deterministic from (study seed, reality index,
// robot index, entry index), so a study can be rebuilt from its seed alone.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/model.h"

namespace habanero::study {

enum class Distribution { uniform, normal, lognormal, choice, fit };

/// A calibration's uncertainty (calibration/fit_file.h): a multivariate normal on the fit's
/// internal scale, each component mapped back by its transform (exp, logistic, identity).
struct FitDistribution {
  std::string file;  ///< as given, resolved against the perturbation file's folder
  std::string hash;  ///< FNV-1a 64 of its bytes, hex
  std::vector<std::string> paths;       ///< the parameters used, as --set paths
  std::vector<std::string> transforms;  ///< "log", "logit", "identity"
  std::vector<double> mean;             ///< internal scale
  /// A factor L (row-major) with L Lᵀ = covariance: lower-triangular (Cholesky) for the
  /// estimate's, the symmetric square root for the robots' spread (often singular).
  std::vector<double> cholesky;
  std::string spread = "estimate";  ///< "estimate" or "robots" (<fit spread>)
};
/// How a draw becomes the parameter's value: `set` (the draw is the value), `scale` (nominal x
/// draw), `add` (nominal + draw). A choice is always `set`.
enum class Apply { set, scale, add };
/// `run`: one draw per simulation (per pseudo-reality); `robot`: each robot its own draw.
enum class Scope { run, robot };

struct Perturbation {
  std::string path;  // a --set path: root.element[.element...].attribute
  int line = 0;      // of the <perturb> element
  Distribution distribution = Distribution::normal;
  Apply apply = Apply::set;
  Scope scope = Scope::run;
  /// uniform: low, high; normal: mean, sd; lognormal: mu, sigma (of the logarithm).
  double a = 0.0, b = 0.0;
  /// Truncation of the draw (not of the resulting value), by rejection.
  std::optional<double> min, max;
  /// choice: the values (texts written as they are) and their weights (default equal).
  std::vector<std::string> values;
  std::vector<double> weights;
  /// fit: the distribution (shared by the entries one <fit> expands into: one per parameter,
  /// `component` its index, `group` the <fit>'s, whose random stream they share).
  std::shared_ptr<const FitDistribution> fit;
  std::size_t component = 0;
  int group = -1;
};

struct PerturbationFile {
  std::string file;
  /// FNV-1a 64 of the file's canonical form, hex.
  std::string hash;
  std::vector<Perturbation> entries;
};

/// Reads a perturbation file; throws core::ModelError listing every problem ("file:line: ...").
PerturbationFile load_perturbations(const core::ModelDocument& document);
PerturbationFile load_perturbations(const std::filesystem::path& file);

/// The draw of entry `entry` for reality `reality` and robot `robot` (-1 for a run-scope entry)
/// of the study with seed `seed`: a number (uniform, normal, lognormal; a fit's component on
/// its natural scale) or the index of a choice, as a double. Throws core::UsageError when the truncation interval keeps less than
/// one draw in 10^4 (it names the entry's line).
double draw(const PerturbationFile& file, std::size_t entry, std::uint64_t seed,
            std::uint64_t reality, int robot);

/// The text the parameter takes for draw `d` given its nominal text; throws core::UsageError
/// (naming the entry) when a numeric entry's nominal value is not a number.
std::string applied_value(const PerturbationFile& file, std::size_t entry, double d,
                          const std::string& nominal);

}  // namespace habanero::study
