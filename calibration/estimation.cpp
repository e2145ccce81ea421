#include "calibration/estimation.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numbers>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/format.h"
#include "core/random.h"

namespace habanero::calibration {

double to_internal(Transform transform, double natural) {
  switch (transform) {
    case Transform::kLog:
      return std::log(natural);
    case Transform::kLogit:
      return std::log(natural / (1.0 - natural));
    case Transform::kIdentity:
      break;
  }
  return natural;
}

double natural_derivative(Transform transform, double u) {
  switch (transform) {
    case Transform::kLog:
      return std::exp(u);
    case Transform::kLogit: {
      const double p = 1.0 / (1.0 + std::exp(-u));
      return p * (1.0 - p);
    }
    case Transform::kIdentity:
      break;
  }
  return 1.0;
}

double FitOptions::effective_loss_scale() const {
  if (loss_scale > 0) return loss_scale;
  return loss == RobustLoss::kHuber ? 1.345 : 2.385;
}

std::vector<std::string> FitOptions::validate() const {
  std::vector<std::string> problems;
  auto value = [](double v) { return report_number(v, 10); };
  if (!(loss_scale >= 0) || !std::isfinite(loss_scale)) {
    problems.push_back("loss_scale = " + value(loss_scale) + ": must be >= 0 (0: default)");
  }
  if (!(outlier_threshold > 0)) {
    problems.push_back("outlier_threshold = " + value(outlier_threshold) + ": must be > 0");
  }
  if (max_iterations < 1) {
    problems.push_back("max_iterations = " + std::to_string(max_iterations) + ": must be >= 1");
  }
  if (!(confidence > 0 && confidence < 1)) {
    problems.push_back("confidence = " + value(confidence) + ": must be in (0, 1)");
  }
  if (!(max_condition_number > 1)) {
    problems.push_back("max_condition_number = " + value(max_condition_number) + ": must be > 1");
  }
  return problems;
}

std::unique_ptr<ceres::LossFunction> make_loss(const FitOptions& options) {
  const double a = options.effective_loss_scale();
  switch (options.loss) {
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(a);
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(a);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

ceres::Solver::Options solver_options(const FitOptions& options) {
  ceres::Solver::Options o;
  // At most a dozen parameters: dense QR is exact and cheap next to evaluating the kinetics.
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = options.max_iterations;
  o.minimizer_progress_to_stdout = false;
  o.logging_type = ceres::SILENT;
  // One thread: results must not depend on scheduling, and the cost functions share a
  // memoised simulation per spot or robot.
  o.num_threads = 1;
  o.function_tolerance = 1e-10;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-10;
  return o;
}

namespace {

class InterruptCallback : public ceres::IterationCallback {
 public:
  explicit InterruptCallback(const std::function<bool()>& interrupted)
      : interrupted_(interrupted) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return interrupted_() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<bool()>& interrupted_;
};

}  // namespace

// Reports a long solve's progress (FitOptions::progress); never changes the solve.
class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(const FitOptions& options, int solve_number)
      : report_(options.progress), every_(options.progress_every), solve_(solve_number) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const double elapsed = seconds_since(start_);
    if (elapsed >= next_) {
      next_ = elapsed + every_;
      char line[160];
      std::snprintf(line, sizeof line, "solve %d, iteration %d, cost %.4g, %.0f s in this solve",
                    solve_, s.iteration, s.cost, elapsed);
      report_(line);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  static double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }
  const std::function<void(const std::string&)>& report_;
  double every_;
  int solve_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double next_ = every_;
};

void solve(const FitOptions& options, const ceres::Solver::Options& solver, ceres::Problem& problem,
           ceres::Solver::Summary& summary) {
  if (options.interrupted && options.interrupted()) throw core::Interrupted();
  ceres::Solver::Options with_callbacks = solver;
  std::optional<InterruptCallback> interrupt;
  if (options.interrupted) {
    interrupt.emplace(options.interrupted);
    with_callbacks.callbacks.push_back(&*interrupt);
  }
  // Solves are numbered within a process, for the progress lines only.
  static thread_local int solves = 0;
  std::optional<ProgressCallback> progress;
  if (options.progress) {
    progress.emplace(options, ++solves);
    with_callbacks.callbacks.push_back(&*progress);
  }
  ceres::Solve(with_callbacks, &problem, &summary);
  if (options.interrupted && options.interrupted()) throw core::Interrupted();
}

double robust_sigma(std::vector<double> values) {
  if (values.empty()) return 0.0;
  auto median = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    double m = *mid;
    if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
    return m;
  };
  const double centre = median(values);
  for (double& v : values) v = std::abs(v - centre);
  // 1.4826 = 1 / Φ⁻¹(3/4): MAD of a Gaussian is 0.6745 σ.
  return 1.4826 * median(values);
}

ceres::Problem::Options unowned_functions() {
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

double define_parameter(ParameterEstimate& e, std::string name, std::string unit,
                        Transform transform, double natural, bool fitted, std::string note) {
  e.name = std::move(name);
  e.unit = std::move(unit);
  e.transform = transform;
  e.fitted = fitted;
  e.value = natural;
  e.note = std::move(note);
  return fitted ? to_internal(transform, natural) : kNaN;
}

std::string report_number(double v, int digits) {
  // The project's formatter, with "n/a" for a value a report does not have.
  return std::isnan(v) ? "n/a" : core::format_number(v, digits);
}

const ParameterEstimate* FitSummary::find(std::string_view name) const {
  for (const auto& p : parameters) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

double robust_variance_factor(const ceres::LossFunction* loss,
                              const std::vector<double>& squared_norms, int block_dimension,
                              int parameters) {
  const double d = block_dimension;
  double psi2 = 0.0, dpsi = 0.0;
  for (double s : squared_norms) {
    double rho[3] = {s, 1.0, 0.0};
    if (loss != nullptr) loss->Evaluate(s, rho);
    psi2 += rho[1] * rho[1] * s / d;
    dpsi += rho[1] + 2.0 * rho[2] * s / d;
  }
  const double n = static_cast<double>(squared_norms.size()) * d;
  const double blocks = static_cast<double>(squared_norms.size());
  if (!(n > parameters) || !(dpsi > 0)) return kNaN;
  // ψ² and ψ' are per residual: sum over blocks of d residuals each.
  const double mean_psi2 = psi2 * d / (n - parameters);
  const double mean_dpsi = dpsi / blocks;
  return mean_psi2 / (mean_dpsi * mean_dpsi);
}

void analyse_uncertainty(ceres::Problem& problem, const std::vector<double*>& blocks,
                         const FitOptions& options, double variance_factor, FitSummary& summary,
                         const ResidualClusters* clusters) {
  summary.confidence = options.confidence;
  summary.variance_factor = variance_factor;
  summary.max_condition_number = options.max_condition_number;
  std::vector<int> fitted;
  std::vector<double*> free_blocks;
  for (int i = 0; i < static_cast<int>(blocks.size()); ++i) {
    if (summary.parameters[i].fitted) {
      fitted.push_back(i);
      free_blocks.push_back(blocks[i]);
    }
  }
  summary.correlated = fitted;
  const int n = static_cast<int>(fitted.size());
  summary.correlation = Eigen::MatrixXd::Constant(n, n, kNaN);

  // Conditioning of the whitened Jacobian with its columns scaled to unit norm (so the number
  // is about parameter confounding, not about the units or the amount of data).
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = free_blocks;
  evaluate.apply_loss_function = false;
  if (clusters) evaluate.residual_blocks = clusters->blocks;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  std::vector<double> residual_values;
  problem.Evaluate(evaluate, &cost, &residual_values, nullptr, &crs);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jacobian(r, crs.cols[k]) = crs.values[k];
  }
  Eigen::VectorXd norms = jacobian.colwise().norm();
  std::string zero_columns;
  for (int j = 0; j < n; ++j) {
    if (!(norms[j] > 0)) {
      zero_columns += (zero_columns.empty() ? "" : ", ") + summary.parameters[fitted[j]].name;
      norms[j] = 1.0;
    }
  }
  const Eigen::MatrixXd scaled = jacobian * norms.cwiseInverse().asDiagonal();
  // Full V: with fewer residuals than parameters (a table of one row) there are fewer singular
  // values than parameters, the smallest is 0, and its direction is in V's last column.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  const auto smallest = [n](const Eigen::VectorXd& values) {
    return values.size() < n ? 0.0 : values[n - 1];
  };
  summary.condition_number =
      (n == 0) ? 1.0
               : (smallest(s) > 0 ? s[0] / smallest(s) : std::numeric_limits<double>::infinity());
  std::string weakest;
  if (n > 0) {
    const Eigen::VectorXd v = svd.matrixV().col(n - 1);
    std::vector<std::pair<double, int>> parts;
    for (int j = 0; j < n; ++j) parts.push_back({std::abs(v[j]), j});
    std::sort(parts.rbegin(), parts.rend());
    for (const auto& [w, j] : parts) {
      if (w < 0.2) break;
      weakest += (weakest.empty() ? "" : " ") + std::string(v[j] < 0 ? "-" : "+") +
                 report_number(w, 2) + " " + summary.parameters[fitted[j]].name;
    }
  }

  ceres::Covariance::Options covariance_options;
  // Dense SVD detects a rank-deficient Jacobian (reciprocal condition of JᵀJ below 1e-14)
  // and refuses, rather than returning a meaningless inverse.
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = 0;
  covariance_options.apply_loss_function = false;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) pairs.emplace_back(free_blocks[a], free_blocks[b]);
  }
  summary.clusters = clusters ? clusters->count : 0;
  const bool enough_clusters = clusters == nullptr || clusters->count > n;
  // Ceres' own rank test for DENSE_SVD (σ_min / σ_max of J below √1e-14), done first so a
  // rank-deficient fit is reported here rather than logged by Ceres as an error.
  bool full_rank = n > 0;
  if (full_rank) {
    const Eigen::VectorXd raw = Eigen::JacobiSVD<Eigen::MatrixXd>(jacobian).singularValues();
    full_rank =
        raw.size() > 0 &&
        smallest(raw) > std::sqrt(covariance_options.min_reciprocal_condition_number) * raw[0];
  }
  summary.covariance_available = full_rank && zero_columns.empty() && enough_clusters &&
                                 (clusters != nullptr || variance_factor > 0) &&
                                 covariance.Compute(pairs, &problem);
  const double z = core::normal_quantile(0.5 + options.confidence / 2);
  if (summary.covariance_available) {
    Eigen::MatrixXd c(n, n);
    for (int a = 0; a < n; ++a) {
      for (int b = a; b < n; ++b) {
        double value = 0.0;
        covariance.GetCovarianceBlock(free_blocks[a], free_blocks[b], &value);
        c(a, b) = c(b, a) = clusters ? value : value * variance_factor;
      }
    }
    if (clusters) {
      // Jackknife over clusters in closed form (CV3; MacKinnon, Nielsen & Webb 2023): leaving
      // cluster k out moves the estimate by −(A − A_k)⁻¹ J_kᵀ r_k = −C J_kᵀ (I − H_kk)⁻¹ r_k,
      // H_kk = J_k C J_kᵀ its leverage, and V = (K−1)/K Σ_k of their outer products. Unlike
      // the plain sandwich it does not shrink when a few clusters carry most of the
      // information about a parameter (the motor lag is seen only where commands change).
      // Rows of block b are consecutive in the Jacobian, in clusters->blocks order.
      const Eigen::Map<const Eigen::VectorXd> r(residual_values.data(),
                                                static_cast<Eigen::Index>(residual_values.size()));
      const int rows_per_block =
          clusters->blocks.empty() ? 0 : crs.num_rows / static_cast<int>(clusters->blocks.size());
      std::vector<std::vector<Eigen::Index>> rows(clusters->count);
      for (std::size_t b = 0; b < clusters->blocks.size(); ++b) {
        for (int k = 0; k < rows_per_block; ++k) {
          rows[clusters->cluster[b]].push_back(static_cast<Eigen::Index>(b) * rows_per_block + k);
        }
      }
      Eigen::MatrixXd v = Eigen::MatrixXd::Zero(n, n);
      bool ok = true;
      for (const auto& members : rows) {
        if (members.empty()) continue;
        const auto m = static_cast<Eigen::Index>(members.size());
        Eigen::MatrixXd jk(m, n);
        Eigen::VectorXd rk(m);
        for (Eigen::Index i = 0; i < m; ++i) {
          jk.row(i) = jacobian.row(members[i]);
          rk[i] = r[members[i]];
        }
        const Eigen::MatrixXd leverage = jk * c * jk.transpose();
        const Eigen::MatrixXd i_minus_h = Eigen::MatrixXd::Identity(m, m) - leverage;
        Eigen::LDLT<Eigen::MatrixXd> ldlt(i_minus_h);
        if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-10)) {
          ok = false;  // one cluster alone determines a direction: no jackknife
          break;
        }
        const Eigen::VectorXd shift = c * jk.transpose() * ldlt.solve(rk);
        v += shift * shift.transpose();
      }
      const double k = clusters->count;
      c = v * ((k - 1) / k);
      if (!ok) summary.covariance_available = false;
      summary.variance_factor = kNaN;
    }
    if (summary.covariance_available) {
      summary.internal_covariance = c;
      summary.internal_estimate.assign(free_blocks.size(), 0.0);
      for (int a = 0; a < n; ++a)
        summary.internal_estimate[static_cast<std::size_t>(a)] = *free_blocks[a];
    }
    for (int a = 0; a < n && summary.covariance_available; ++a) {
      ParameterEstimate& p = summary.parameters[fitted[a]];
      const double u = *free_blocks[a];
      const double sd = std::sqrt(std::max(c(a, a), 0.0));
      p.standard_error = std::abs(natural_derivative(p.transform, u)) * sd;
      p.lower = to_natural(p.transform, u - z * sd);
      p.upper = to_natural(p.transform, u + z * sd);
      for (int b = 0; b < n; ++b) {
        // Element-wise monotone transforms leave delta-method correlations unchanged.
        summary.correlation(a, b) = c(a, b) / std::sqrt(c(a, a) * c(b, b));
      }
    }
  }
  summary.ill_conditioned =
      !summary.covariance_available || !(summary.condition_number <= options.max_condition_number);
  std::string why;
  if (!zero_columns.empty()) {
    why = "no data constrains " + zero_columns;
  } else if (!summary.covariance_available) {
    why = "rank-deficient: the covariance cannot be computed";
  } else if (summary.ill_conditioned) {
    why = "condition number " + report_number(summary.condition_number, 3) + " > " +
          report_number(options.max_condition_number, 3);
  }
  summary.conditioning =
      (summary.ill_conditioned ? "ILL-CONDITIONED: " + why : std::string("well-conditioned")) +
      (weakest.empty() ? "" : "; least determined combination: " + weakest);
}

std::string FitSummary::brief_report() const {
  std::ostringstream out;
  int fitted = 0;
  for (const auto& p : parameters) fitted += p.fitted ? 1 : 0;
  out << title << ": " << fitted << " of " << parameters.size() << " parameters, " << residual_count
      << " residuals (" << outlier_count << " outliers), cost " << report_number(initial_cost, 4)
      << " -> " << report_number(final_cost, 4) << ", " << iterations << " iterations, "
      << termination << ", residual RMS without outliers";
  bool one_unit = true;
  for (const auto& g : residuals) one_unit = one_unit && g.unit == residuals.front().unit;
  for (std::size_t g = 0; g < residuals.size(); ++g) {
    out << (g ? "," : "") << " " << residuals[g].name << " "
        << report_number(residuals[g].rms_inliers, 3) << (one_unit ? "" : " " + residuals[g].unit);
  }
  if (!residuals.empty() && one_unit) out << " " << residuals.front().unit;
  out << ", condition " << report_number(condition_number, 3) << ": "
      << (ill_conditioned ? "ILL-CONDITIONED" : "well-conditioned");
  return out.str();
}

std::string FitSummary::full_report() const {
  std::ostringstream out;
  char line[256];
  out << title << "\n\n";
  out << "Data: " << data << "\n";
  for (const auto& s : sources) out << "  " << s << "\n";
  out << "\nParameters (" << report_number(100 * confidence, 3)
      << " % intervals computed on the log/logit scale the fit works on):\n";
  std::snprintf(line, sizeof line, "  %-3s %-28s %-13s %-12s %-29s %s\n", "#", "name", "value",
                "std. error", "interval", "unit");
  out << line;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const auto& p = parameters[i];
    if (p.fitted) {
      const std::string interval =
          "[" + report_number(p.lower, 5) + ", " + report_number(p.upper, 5) + "]";
      std::snprintf(line, sizeof line, "  %-3zu %-28s %-13s %-12s %-29s %s\n", i + 1,
                    p.name.c_str(), report_number(p.value, 6).c_str(),
                    report_number(p.standard_error, 3).c_str(), interval.c_str(), p.unit.c_str());
    } else {
      std::snprintf(line, sizeof line, "  %-3zu %-28s %-13s %-42s %s\n", i + 1, p.name.c_str(),
                    report_number(p.value, 6).c_str(),
                    ("held: " + (p.note.empty() ? std::string("not fitted") : p.note)).c_str(),
                    p.unit.c_str());
    }
    out << line;
  }
  if (covariance_available && !correlated.empty()) {
    out << "\nCorrelations of the fitted parameters (by #):\n      ";
    for (int j : correlated) {
      std::snprintf(line, sizeof line, "%7d", j + 1);
      out << line;
    }
    out << "\n";
    for (std::size_t a = 0; a < correlated.size(); ++a) {
      std::snprintf(line, sizeof line, "  %-4d", correlated[a] + 1);
      out << line;
      for (std::size_t b = 0; b < correlated.size(); ++b) {
        std::snprintf(line, sizeof line, "%7.3f",
                      correlation(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)));
        out << line;
      }
      out << "\n";
    }
  } else {
    out << "\nNo covariance: standard errors, intervals and correlations are not available.\n";
  }
  out << "\nResiduals (noise scale sigma = 1.4826 MAD, used to whiten):\n";
  for (const auto& g : residuals) {
    std::snprintf(line, sizeof line,
                  "  %-9s sigma %-9s RMS %-9s RMS without outliers %-9s %s; %zu values, %zu "
                  "outliers\n",
                  g.name.c_str(), report_number(g.sigma, 4).c_str(),
                  report_number(g.rms_all, 4).c_str(), report_number(g.rms_inliers, 4).c_str(),
                  g.unit.c_str(), g.count, g.outliers);
    out << line;
  }
  if (clusters > 0) {
    out << "\nCovariance: cluster jackknife (CV3) over " << clusters
        << " clusters, from C = (J'J)^-1 of the inliers by ceres::Covariance\n";
  } else {
    out << "\nCovariance: ceres::Covariance (J'J)^-1 of the inliers x variance factor "
        << report_number(variance_factor, 4)
        << " (M-estimator sandwich; 1 = residuals exactly at their noise scale)\n";
  }
  out << "\nConditioning: condition number " << report_number(condition_number, 4) << " (threshold "
      << report_number(max_condition_number, 3) << "): " << conditioning << "\n";
  out << "\nSolver: " << starts << " starting point" << (starts == 1 ? "" : "s") << ", "
      << iterations << " iterations in all, cost " << report_number(initial_cost, 6) << " -> "
      << report_number(final_cost, 6) << ", termination " << termination << ", "
      << report_number(seconds, 3) << " s\n";
  if (!notes.empty()) {
    out << "\nNotes:\n";
    for (const auto& n : notes) out << "  - " << n << "\n";
  }
  out << "\nCeres report of the last solve:\n" << solver_report << "\n";
  return out.str();
}

}  // namespace habanero::calibration
