#pragma once
// What the photochromic and motion fits share: parameter transforms, fit options, robust
// losses, the covariance analysis (standard errors, intervals, correlations, conditioning) and
// the summary with its brief and full reports (after ceres::Solver::Summary).
//
// Statistical model: residuals are divided by a noise scale per residual group (a colour
// channel, a pose component) estimated robustly from the data, so that a whitened residual has
// unit variance where the model fits; a robust loss then bounds the pull of outliers. The
// covariance is ceres::Covariance on the residuals that are not outliers with no loss, i.e.
// (JᵀJ)⁻¹ of the whitened Jacobian: the Gauss–Newton covariance of least squares on the inliers.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

namespace habanero::calibration {

/// How the optimiser sees a parameter: positive values by their logarithm, fractions in (0, 1)
/// by their logit, so the internal value is unconstrained, and intervals computed on the
/// internal scale map back inside the natural bounds.
enum class Transform { kLog, kLogit, kIdentity };

double to_internal(Transform transform, double natural);
template <typename T>
T to_natural(Transform transform, const T& u) {
  using std::exp;
  switch (transform) {
    case Transform::kLog:
      return exp(u);
    case Transform::kLogit:
      return 1.0 / (1.0 + exp(-u));
    case Transform::kIdentity:
      break;
  }
  return u;
}
/// d natural / d internal at internal value u.
double natural_derivative(Transform transform, double u);

enum class RobustLoss { kCauchy, kHuber, kNone };

struct FitOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  /// Scale of the robust loss in noise standard deviations; 0 chooses the value at which the
  /// loss keeps 95 % of least squares' efficiency on Gaussian noise: 2.385 for Cauchy, 1.345
  /// for Huber (Holland & Welsch 1977).
  double loss_scale = 0.0;
  /// Whitened residuals beyond this are outliers: counted, and left out of the covariance.
  double outlier_threshold = 4.0;
  /// Solver iterations per solve (a fit runs a few solves).
  int max_iterations = 200;
  /// Confidence level of the reported intervals.
  double confidence = 0.95;
  /// Fits whose equilibrated Jacobian has a larger condition number are ill-conditioned.
  double max_condition_number = 1e3;
  /// Polled at every solver iteration; returning true abandons the fit by throwing
  /// core::Interrupted (Ctrl-C in the command line). Empty: never.
  std::function<bool()> interrupted;
  /// Long fits (10^6 observations take minutes): called with a line such as "solve 3, iteration
  /// 41, cost 1.52e+04, 63 s" at most every `progress_every` seconds once a solve has run that
  /// long. Empty: silent.
  std::function<void(const std::string&)> progress;
  double progress_every = 5.0;

  /// Every rule broken, as "field = value: rule"; empty if usable.
  std::vector<std::string> validate() const;
  /// The loss scale in use (loss_scale, or the default of the loss).
  double effective_loss_scale() const;
};

/// A loss function for whitened residuals, nullptr for kNone.
std::unique_ptr<ceres::LossFunction> make_loss(const FitOptions& options);
/// Solver settings shared by the fits: dense (few parameters), silent, deterministic.
ceres::Solver::Options solver_options(const FitOptions& options);
/// Problem options for residual blocks whose cost and loss functions are owned by the fit (one
/// loss shared by every block, cost functions shared by two problems).
ceres::Problem::Options unowned_functions();

/// Runs ceres::Solve, stopping when options.interrupted() says so: then throws
/// core::Interrupted, so no half-fitted model is ever written.
void solve(const FitOptions& options, const ceres::Solver::Options& solver, ceres::Problem& problem,
           ceres::Solver::Summary& summary);

/// 1.4826 × median absolute deviation from the median: the standard deviation of Gaussian
/// noise, unmoved by up to half the values being outliers. 0 for no values.
double robust_sigma(std::vector<double> values);

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The value part of a scalar that may be a Ceres jet (cache keys, constants in residuals).
inline double value_of(double v) { return v; }
template <int N>
double value_of(const ceres::Jet<double, N>& v) {
  return v.a;
}

/// A trajectory simulated once per parameter point and read sample by sample by the residual
/// blocks that share it (Ceres evaluates each block on its own, at the same point): memoised on
/// the values of the N parameters, one entry for doubles and one for `Jet`s. A mutex keeps it
/// correct if Ceres ever evaluates blocks concurrently (the fits run single-threaded).
/// `Trajectory<T>` is the simulated sequence, indexed by sample.
template <std::size_t N, typename Jet, template <typename> class Trajectory>
class TrajectoryCache {
 public:
  /// Sample i of the trajectory at the parameters *p[0..N), after simulate(trajectory) if the
  /// point changed since the last call for this scalar type.
  template <typename T, typename Simulate>
  auto sample(const T* const* p, std::size_t i, const Simulate& simulate) {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry<T>& e = entry<T>();
    std::array<double, N> key;
    for (std::size_t k = 0; k < N; ++k) key[k] = value_of(*p[k]);
    if (!e.valid || e.key != key) {
      simulate(e.trajectory);
      e.key = key;
      e.valid = true;
    }
    return e.trajectory[i];
  }

 private:
  template <typename T>
  struct Entry {
    bool valid = false;
    std::array<double, N> key{};
    Trajectory<T> trajectory;
  };
  template <typename T>
  Entry<T>& entry() {
    static_assert(std::is_same_v<T, double> || std::is_same_v<T, Jet>);
    if constexpr (std::is_same_v<T, double>) {
      return double_entry_;
    } else {
      return jet_entry_;
    }
  }

  std::mutex mutex_;
  Entry<double> double_entry_;
  Entry<Jet> jet_entry_;
};

struct ParameterEstimate {
  std::string name;  ///< as in the model file, e.g. "fading.fast_rate"
  std::string unit;  ///< e.g. "1/s"
  Transform transform = Transform::kLog;
  bool fitted = true;            ///< false: held at the prior's value
  double value = 0.0;            ///< natural value
  double standard_error = kNaN;  ///< delta method from the internal covariance
  double lower = kNaN;           ///< confidence interval, computed on the internal scale
  double upper = kNaN;
  std::string note;  ///< why it is held, or where it comes from
  bool covers(double truth) const { return truth >= lower && truth <= upper; }
};

/// Fills `e` before a fit (name, unit, transform, starting value, held or fitted, note) and
/// returns the starting point in internal coordinates (NaN for a held parameter).
double define_parameter(ParameterEstimate& e, std::string name, std::string unit,
                        Transform transform, double natural, bool fitted, std::string note);

/// Residuals of one kind (a colour channel, position, heading) in the data's units.
struct ResidualGroup {
  std::string name;
  std::string unit;
  double sigma = 0.0;        ///< robust noise scale used for whitening
  double rms_all = 0.0;      ///< RMS of every residual
  double rms_inliers = 0.0;  ///< RMS without the outliers
  std::size_t count = 0;
  std::size_t outliers = 0;
};

struct FitSummary {
  std::string title;  ///< "Photochromic fit", "Motion fit"
  std::string data;   ///< description of the data
  std::vector<std::string> sources;
  std::vector<ParameterEstimate> parameters;
  /// Correlations between the fitted parameters (rows/columns in `correlated` order).
  std::vector<int> correlated;
  Eigen::MatrixXd correlation;
  /// The estimate and its covariance on the internal scale (logarithms, logits: each
  /// parameter's `transform`), rows/columns in `correlated` order; empty unless
  /// covariance_available. What a perturbation file draws from (calibration/fit_file.h).
  std::vector<double> internal_estimate;
  Eigen::MatrixXd internal_covariance;
  std::vector<ResidualGroup> residuals;
  std::size_t residual_count = 0;
  std::size_t outlier_count = 0;

  // Solver.
  /// Cost ½Σr² of the whitened inlier residuals at the starting point and at the estimate
  /// (same noise scales, same residuals: comparable).
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;       ///< over every solve
  int starts = 1;           ///< starting points tried
  std::string termination;  ///< of the last solve
  bool converged = false;
  double seconds = 0.0;
  std::string solver_report;  ///< Ceres' full report of the last solve

  // Uncertainty.
  double confidence = 0.95;
  bool covariance_available = false;
  double variance_factor = 1.0;    ///< applied to (JᵀJ)⁻¹, see robust_variance_factor()
  int clusters = 0;                ///< > 0: cluster-robust sandwich over this many clusters
  double condition_number = kNaN;  ///< of the whitened Jacobian with unit-norm columns
  double max_condition_number = 0.0;
  bool ill_conditioned = true;
  std::string conditioning;  ///< why ill-conditioned, and the weakest parameter combination
  std::vector<std::string> notes;

  const ParameterEstimate* find(std::string_view name) const;
  /// One line, like Ceres' BriefReport.
  std::string brief_report() const;
  /// Parameters, errors, intervals, correlations, residuals, conditioning and the solver's
  /// report.
  std::string full_report() const;
};

/// Variance factor of an M-estimator against least squares (Huber 1981, §7.6): the
/// sandwich covariance A⁻¹BA⁻¹ with A = Σ ψ'ᵢ JᵢᵀJᵢ, B = Σ ψᵢ² JᵢᵀJᵢ reduces to
/// [Σ ψ² / (n − p)] / [Σ ψ' / n]² · (JᵀJ)⁻¹ when the weights do not depend on the Jacobian
/// rows. For a block of d whitened residuals with squared norm s and loss ρ(s):
/// ψ² = ρ'(s)² s / d, ψ' = ρ'(s) + 2 ρ''(s) s / d. With no loss it is the reduced χ² (the
/// residual variance against the whitening scale); for a robust loss on Gaussian noise about
/// 1/efficiency. `squared_norms` are the inlier blocks' s.
double robust_variance_factor(const ceres::LossFunction* loss,
                              const std::vector<double>& squared_norms, int block_dimension,
                              int parameters);

/// Residual blocks grouped into clusters whose noise may be correlated inside a cluster but
/// not across clusters (the motion fit's prediction windows, which share a start pose).
struct ResidualClusters {
  std::vector<ceres::ResidualBlockId> blocks;  ///< every residual block of the problem
  std::vector<int> cluster;                    ///< cluster of each block, 0 .. count−1
  int count = 0;
};

/// Fills standard errors, intervals, correlations and conditioning of `summary.parameters`
/// (parameter i lives in blocks[i], internal scale) from `problem`, which must hold the inlier
/// residuals whitened and without loss, with the parameters not fitted set constant.
/// ceres::Covariance gives C = (JᵀJ)⁻¹. Without clusters the covariance is
/// `variance_factor` · C (robust_variance_factor()); with clusters it is the cluster-robust
/// sandwich C [Σ_k g_k g_kᵀ] C · K/(K−1), g_k = Σ_{i in k} Jᵢᵀ rᵢ (Liang & Zeger 1986), which
/// stays honest when residuals inside a cluster are correlated.
void analyse_uncertainty(ceres::Problem& problem, const std::vector<double*>& blocks,
                         const FitOptions& options, double variance_factor, FitSummary& summary,
                         const ResidualClusters* clusters = nullptr);

/// core::format_number (%.*g style), with "n/a" for a value a report does not have (NaN).
std::string report_number(double v, int digits = 6);

}  // namespace habanero::calibration
