#include "calibration/fit_photochromic.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/model.h"
#include "core/random.h"
#include "photochromic/kinetics.h"

namespace habanero::calibration {

namespace {

// Parameter layout: one size-1 block each, so any of them can be held constant.
enum Index {
  kColouring = 0,
  kShare,
  kFastRate,
  kSlowRate,
  kFatigue,
  kWhite,                         // + channel
  kDensity = kWhite + kChannels,  // + channel
  kParameterCount = kDensity + kChannels
};
constexpr int kKinetic = 5;  // kColouring .. kFatigue
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr const char* kChannelName[kChannels] = {"r", "g", "b"};

// Blocks of one residual: the five kinetic parameters, then the channel's white and density.
constexpr int kBlocks = kKinetic + 2;
using Jet = ceres::Jet<double, kBlocks>;

// A spot's history as a list of constant-irradiance steps: advance dt at irradiance, then, if
// sample >= 0, the spot is observed (the sample sees the state at the end of the step; the
// irradiance that starts at a sample's time acts after it).
struct Step {
  double dt;
  double irradiance;
  int sample;
};

std::vector<Step> build_program(const FloorSpot& spot) {
  std::vector<Step> steps;
  double t = spot.start_time();
  double e = spot.irradiance_at(t);
  std::size_t next_change = 0;
  while (next_change < spot.schedule.size() && spot.schedule[next_change].start <= t) {
    ++next_change;
  }
  for (std::size_t i = 0; i < spot.samples.size(); ++i) {
    const double ts = spot.samples[i].time;
    while (next_change < spot.schedule.size() && spot.schedule[next_change].start < ts) {
      const auto& change = spot.schedule[next_change++];
      steps.push_back({change.start - t, e, -1});
      t = change.start;
      e = change.irradiance;
    }
    steps.push_back({ts - t, e, static_cast<int>(i)});
    t = ts;
    while (next_change < spot.schedule.size() && spot.schedule[next_change].start <= ts) {
      e = spot.schedule[next_change++].irradiance;
    }
  }
  return steps;
}

// The coloured fraction of one spot at each of its samples, as a function of the kinetic
// parameters. Every residual of the spot needs the whole history up to its sample, so the
// history is simulated once per parameter value and scalar type and shared by the spot's
// residual blocks (TrajectoryCache, calibration/estimation.h). This keeps a robust loss per
// observation, which a cost function per spot could not have (Ceres applies a loss to a whole
// residual block), at O(samples) cost per evaluation instead of O(samples²).
class SpotTrajectory {
 public:
  SpotTrajectory(std::vector<Step> steps, std::size_t samples, bool fit_fatigue,
                 double fixed_fatigue)
      : steps_(std::move(steps)),
        samples_(samples),
        fit_fatigue_(fit_fatigue),
        fixed_fatigue_(fixed_fatigue) {}

  template <typename T>
  T coloured(const T* const* kinetic, int sample) {
    return cache_.sample(kinetic, static_cast<std::size_t>(sample),
                         [&](std::vector<T>& x) { simulate(kinetic, x); });
  }

  /// Coloured fraction per sample and colourable fraction, in doubles (predictions, plots).
  std::vector<double> coloured_fractions(const double* u) {
    const double* kinetic[kKinetic] = {u + kColouring, u + kShare, u + kFastRate, u + kSlowRate,
                                       u + kFatigue};
    std::vector<double> x;
    simulate<double>(kinetic, x);
    return x;
  }

 private:
  template <typename T>
  void simulate(const T* const* kinetic, std::vector<T>& x) const {
    const T k = to_natural(Transform::kLog, *kinetic[kColouring]);
    const T share = to_natural(Transform::kLogit, *kinetic[kShare]);
    const T rate[2] = {to_natural(Transform::kLog, *kinetic[kFastRate]),
                       to_natural(Transform::kLog, *kinetic[kSlowRate])};
    const T beta =
        fit_fatigue_ ? to_natural(Transform::kLogit, *kinetic[kFatigue]) : T(fixed_fatigue_);
    photochromic::PopulationStateT<T> state[2] = {{T(0.0), share}, {T(0.0), 1.0 - share}};
    x.assign(samples_, T(0.0));
    for (const Step& step : steps_) {
      if (step.dt > 0) {
        const T k_uv = k * step.irradiance;
        for (int p = 0; p < 2; ++p) {
          state[p] = photochromic::evolve_population(state[p], k_uv, rate[p], beta, step.dt);
        }
      }
      if (step.sample >= 0) x[step.sample] = state[0].coloured + state[1].coloured;
    }
  }

  std::vector<Step> steps_;
  std::size_t samples_;
  bool fit_fatigue_;
  double fixed_fatigue_;
  template <typename T>
  using Fractions = std::vector<T>;
  TrajectoryCache<kKinetic, Jet, Fractions> cache_;
};

// Whitened residual of one channel of one sample.
struct ChannelResidual {
  SpotTrajectory* trajectory;
  int sample;
  FloorObservable observable;
  double observed;
  const double* sigma;  // the channel's noise scale, re-estimated between solves

  template <typename T>
  bool operator()(const T* colouring, const T* share, const T* fast, const T* slow,
                  const T* fatigue, const T* white, const T* density, T* residual) const {
    const T* kinetic[kKinetic] = {colouring, share, fast, slow, fatigue};
    const T x = trajectory->coloured<T>(kinetic, sample);
    const T predicted = predict_observation(observable, to_natural(Transform::kLogit, *white),
                                            to_natural(Transform::kLog, *density), x);
    residual[0] = (predicted - observed) / *sigma;
    return true;
  }
};

// Smallest noise scale assumed: 8-bit values are quantised (uniform error, σ = 1/√12).
double sigma_floor(FloorObservable observable) {
  return (observable == FloorObservable::kSrgb8 || observable == FloorObservable::kLinear8) ? 0.2887
                                                                                            : 1e-4;
}

// Observation converted to reflectance (for starting values); NaN for density data.
double to_reflectance(FloorObservable observable, double v) {
  switch (observable) {
    case FloorObservable::kSrgb8:
      return srgb8_to_linear(v);
    case FloorObservable::kLinear8:
      return v / 255.0;
    case FloorObservable::kReflectance:
      return v;
    case FloorObservable::kDensity:
      break;
  }
  return kNaN;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::string comment_safe(std::string s) {
  // "--" may not appear inside an XML comment.
  for (std::size_t p; (p = s.find("--")) != std::string::npos;) s.replace(p, 2, "- -");
  return s;
}

}  // namespace

double srgb8_to_linear(double counts) {
  const double v = counts / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

std::vector<std::string> PhotochromicFitOptions::validate() const {
  auto problems = fit.validate();
  for (double f : start_factors) {
    if (!(f > 0) || !std::isfinite(f)) {
      problems.push_back("start_factors: " + report_number(f) + ": must be > 0");
    }
  }
  return problems;
}

namespace {

void check_inputs(const FloorData& data, const photochromic::PhotochromicMaterial& prior,
                  const PhotochromicFitOptions& options) {
  if (const auto problems = options.validate(); !problems.empty()) {
    std::string message = "photochromic fit options:";
    for (const auto& p : problems) message += "\n  " + p;
    throw core::UsageError(message);
  }
  if (const auto problems = prior.validate(); !problems.empty()) {
    throw core::UsageError("prior material '" + prior.name + "': " + problems.front());
  }
  if (data.spots.empty() || data.observation_count() == 0) {
    throw core::UsageError(data.description + ": no observations to fit");
  }
}

// One photochromic fit, step by step (run() says the order). The Ceres problems hold pointers
// into the parameters u_ and the noise scales sigma_, so a fitter is neither copied nor moved.
class PhotochromicFitter {
 public:
  PhotochromicFitter(const FloorData& data, const photochromic::PhotochromicMaterial& prior,
                     const PhotochromicFitOptions& options)
      : data_(data),
        prior_(prior),
        options_(options),
        observable_(data.observable),
        density_data_(data.observable == FloorObservable::kDensity),
        estimates_(kParameterCount),
        loss_(make_loss(options.fit)),
        solver_(solver_options(options.fit)) {
    summary_.title = "Photochromic fit";
  }
  PhotochromicFitter(const PhotochromicFitter&) = delete;
  PhotochromicFitter& operator=(const PhotochromicFitter&) = delete;

  PhotochromicFit run() {
    define_parameters();
    make_trajectories();
    estimate_noise_and_white();
    estimate_densities();
    add_residual_blocks();
    set_bounds();
    solve_from_starting_points();
    reestimate_noise_and_solve();
    solve_inliers();
    summarise_residuals();
    compute_uncertainty();
    describe_solve();
    return result();
  }

 private:
  // One residual block: a channel of a sample of a spot.
  struct Residual {
    int spot, sample, channel;
    ceres::CostFunction* cost;
  };

  void define(int i, std::string name, std::string unit, Transform t, double natural, bool fitted,
              std::string note) {
    u_[i] = define_parameter(estimates_[i], std::move(name), std::move(unit), t, natural, fitted,
                             std::move(note));
  }

  // Parameters, their names in the material file and their starting values.
  void define_parameters() {
    define(kColouring, "colouring.per_irradiance", "m^2/J", Transform::kLog,
           prior_.colouring_per_irradiance > 0 ? prior_.colouring_per_irradiance : 0.1, true, "");
    define(kShare, "fading.fast_share", "1", Transform::kLogit,
           std::clamp(prior_.fast_share, 0.05, 0.95), true, "");
    define(kFastRate, "fading.fast_rate", "1/s", Transform::kLog, prior_.fast_fading_rate, true,
           "");
    // Distinct starting rates: equal ones would leave the two populations indistinguishable.
    define(kSlowRate, "fading.slow_rate", "1/s", Transform::kLog,
           std::min(prior_.slow_fading_rate, 0.5 * prior_.fast_fading_rate), true, "");
    define(kFatigue, "fatigue.per_conversion", "1", Transform::kLogit,
           options_.fit_fatigue ? std::clamp(prior_.fatigue_per_conversion, 1e-4, 0.5)
                                : prior_.fatigue_per_conversion,
           options_.fit_fatigue, "prior's value (fatigue not fitted)");
    for (int c = 0; c < kChannels; ++c) {
      const bool present = data_.channels[c];
      define(kWhite + c, std::string("appearance.white.") + kChannelName[c], "1", Transform::kLogit,
             prior_.white_reflectance[c], present && !density_data_,
             !present ? "prior's value (channel not in the data)"
                      : "prior's value (density data do not determine the white floor)");
      define(kDensity + c, std::string("appearance.density.") + kChannelName[c], "1",
             Transform::kLog, std::max(prior_.coloured_density[c], 1e-3), present,
             "prior's value (channel not in the data)");
      if (!present) estimates_[kDensity + c].value = prior_.coloured_density[c];
    }
    // Constant blocks still need finite storage.
    for (int i = 0; i < kParameterCount; ++i) {
      if (!estimates_[i].fitted) {
        u_[i] = estimates_[i].transform == Transform::kLog
                    ? std::log(std::max(estimates_[i].value, 1e-300))
                    : (estimates_[i].transform == Transform::kLogit
                           ? to_internal(Transform::kLogit,
                                         std::clamp(estimates_[i].value, 1e-12, 1 - 1e-12))
                           : estimates_[i].value);
      }
    }
  }

  // Spot histories.
  void make_trajectories() {
    for (const auto& spot : data_.spots) {
      trajectories_.push_back(
          std::make_unique<SpotTrajectory>(build_program(spot), spot.samples.size(),
                                           options_.fit_fatigue, prior_.fatigue_per_conversion));
    }
  }

  // Starting appearance from the data: the white floor from samples before any UV (or the
  // brightest values), the densities by a log-linear fit against the prior's kinetics
  // (estimate_densities()). The first noise scales come from differences of samples.
  void estimate_noise_and_white() {
    for (int c = 0; c < kChannels; ++c) {
      if (!data_.channels[c]) continue;
      std::vector<double> before, all, steps;
      for (const auto& spot : data_.spots) {
        const double first_uv = spot.schedule.empty() ? kInfinity : spot.schedule.front().start;
        const FloorSample* previous = nullptr;
        for (const auto& s : spot.samples) {
          if (!s.observed[c]) continue;
          all.push_back(s.value[c]);
          if (s.time <= first_uv) before.push_back(s.value[c]);
          if (previous) steps.push_back(s.value[c] - previous->value[c]);
          previous = &s;
        }
      }
      // Differences of neighbouring samples are noise (√2 σ) except at the few sharp changes,
      // which the median ignores.
      sigma_[c] = std::max(robust_sigma(steps) / std::sqrt(2.0), sigma_floor(observable_));
      if (!density_data_) {
        const double white_value = before.empty() ? percentile(all, 0.95) : percentile(before, 0.5);
        const double w = std::clamp(to_reflectance(observable_, white_value), 0.02, 0.995);
        estimates_[kWhite + c].value = w;
        u_[kWhite + c] = to_internal(Transform::kLogit, w);
      }
    }
  }

  void estimate_densities() {
    std::array<double, kChannels> sxx{}, sxd{};
    for (std::size_t s = 0; s < data_.spots.size(); ++s) {
      const auto x = trajectories_[s]->coloured_fractions(u_.data());
      for (std::size_t i = 0; i < x.size(); ++i) {
        const auto& sample = data_.spots[s].samples[i];
        for (int c = 0; c < kChannels; ++c) {
          if (!sample.observed[c] || x[i] < 0.01) continue;
          double d;
          if (density_data_) {
            d = sample.value[c] / 2.0;
          } else {
            const double r = to_reflectance(observable_, sample.value[c]);
            if (!(r > 0)) continue;
            d = -std::log10(r / estimates_[kWhite + c].value) / 2.0;
          }
          sxx[c] += x[i] * x[i];
          sxd[c] += x[i] * d;
        }
      }
    }
    for (int c = 0; c < kChannels; ++c) {
      if (!data_.channels[c] || !(sxx[c] > 0)) continue;
      const double density = std::clamp(sxd[c] / sxx[c], 1e-3, 5.0);
      u_[kDensity + c] = std::log(density);
    }
  }

  std::vector<double*> blocks_of(int c) {
    return std::vector<double*>{&u_[kColouring], &u_[kShare],     &u_[kFastRate],   &u_[kSlowRate],
                                &u_[kFatigue],   &u_[kWhite + c], &u_[kDensity + c]};
  }

  // One residual block per observed channel of a sample, in the robust problem that is
  // solved. Cost functions are shared with the inlier problem (solve_inliers()), so neither
  // problem owns them.
  void add_residual_blocks() {
    for (std::size_t s = 0; s < data_.spots.size(); ++s) {
      const auto& spot = data_.spots[s];
      for (std::size_t i = 0; i < spot.samples.size(); ++i) {
        for (int c = 0; c < kChannels; ++c) {
          if (!spot.samples[i].observed[c]) continue;
          costs_.push_back(std::make_unique<
                           ceres::AutoDiffCostFunction<ChannelResidual, 1, 1, 1, 1, 1, 1, 1, 1>>(
              new ChannelResidual{trajectories_[s].get(), static_cast<int>(i), observable_,
                                  spot.samples[i].value[c], &sigma_[c]}));
          residuals_.push_back({static_cast<int>(s), static_cast<int>(i), c, costs_.back().get()});
        }
      }
    }
    for (const auto& r : residuals_) {
      problem_.AddResidualBlock(r.cost, loss_.get(), blocks_of(r.channel));
    }
  }

  // Bounds on the internal scale, far outside any plausible coating: they keep a wild trial
  // step from a poor starting point from overflowing exp(), and a fit that ends on one is
  // reported.
  void set_bounds() {
    bounds_[kColouring] = {std::log(1e-8), std::log(1e4)};  // m^2/J
    bounds_[kShare] = {-25.0, 25.0};
    bounds_[kFastRate] = bounds_[kSlowRate] = {std::log(1e-7), std::log(1e3)};  // 1/s
    bounds_[kFatigue] = {-25.0, 25.0};
    for (int c = 0; c < kChannels; ++c) {
      bounds_[kWhite + c] = {-25.0, 25.0};
      bounds_[kDensity + c] = {std::log(1e-6), std::log(20.0)};
    }
    for (int i = 0; i < kParameterCount; ++i) {
      if (estimates_[i].fitted) u_[i] = std::clamp(u_[i], bounds_[i].first, bounds_[i].second);
    }
    constrain(problem_);
  }

  // The bounds, and the parameters not fitted held constant, in problem p.
  void constrain(ceres::Problem& p) {
    for (int i = 0; i < kParameterCount; ++i) {
      if (!p.HasParameterBlock(&u_[i])) continue;
      if (!estimates_[i].fitted) {
        p.SetParameterBlockConstant(&u_[i]);
        continue;
      }
      p.SetParameterLowerBound(&u_[i], 0, bounds_[i].first);
      p.SetParameterUpperBound(&u_[i], 0, bounds_[i].second);
    }
  }

  double solve_robust(ceres::Problem& p) {
    solve(options_.fit, solver_, p, solved_);
    summary_.iterations += static_cast<int>(solved_.iterations.size());
    return solved_.final_cost;
  }

  void solve_from_starting_points() {
    // The starting points only choose a basin: on a large data set they are compared on a
    // fixed, evenly spread subset of about kStartResiduals residuals (a 10^6-row table would
    // otherwise take one full solve per start), and the full problem is solved from the best.
    constexpr std::size_t kStartResiduals = 20000;
    const std::size_t stride = (residuals_.size() + kStartResiduals - 1) / kStartResiduals;
    std::optional<ceres::Problem> subset;
    if (stride > 1) {
      subset.emplace(unowned_functions());
      for (std::size_t k = 0; k < residuals_.size(); ++k) {
        // A multiplicative hash, so that no channel or spot is left out by a regular stride.
        if ((static_cast<std::uint64_t>(k) * 11400714819323198485ull >> 40) % stride != 0) {
          continue;
        }
        subset->AddResidualBlock(residuals_[k].cost, loss_.get(), blocks_of(residuals_[k].channel));
      }
      constrain(*subset);
    }
    ceres::Problem& start_problem = subset ? *subset : problem_;

    // Starting points: the prior and the kinetic rates scaled together, then the best one.
    start_ = u_;
    std::array<double, kParameterCount> best = u_;
    double best_cost = kInfinity;
    std::vector<double> factors = {1.0};
    factors.insert(factors.end(), options_.start_factors.begin(), options_.start_factors.end());
    for (std::size_t k = 0; k < factors.size(); ++k) {
      u_ = start_;
      for (int i : {kColouring, kFastRate, kSlowRate}) u_[i] += std::log(factors[k]);
      const double cost = solve_robust(start_problem);
      if (solved_.termination_type != ceres::FAILURE && cost < best_cost) {
        best_cost = cost;
        best = u_;
      }
    }
    summary_.starts = static_cast<int>(factors.size());
    u_ = best;
  }

  // The residual of block r in the data's unit (not whitened).
  double raw_residual(const Residual& r) {
    double value = 0.0;
    const auto blocks = blocks_of(r.channel);
    r.cost->Evaluate(blocks.data(), &value, nullptr);
    return value * sigma_[r.channel];
  }

  // Re-estimate the noise scales from the residuals of the best fit, then solve again: the
  // first scales came from sample differences, which also contain the signal's changes.
  void reestimate_noise_and_solve() {
    for (int round = 0; round < 2; ++round) {
      std::array<std::vector<double>, kChannels> by_channel;
      for (const auto& r : residuals_) by_channel[r.channel].push_back(raw_residual(r));
      for (int c = 0; c < kChannels; ++c) {
        if (data_.channels[c]) {
          sigma_[c] = std::max(robust_sigma(by_channel[c]), sigma_floor(observable_));
        }
      }
      solve_robust(problem_);
    }
    if (solved_.termination_type == ceres::FAILURE) {
      throw std::runtime_error("photochromic fit failed: " + solved_.message);
    }
  }

  // Outliers by the robust fit; then least squares on the inliers. The robust loss finds the
  // basin and exposes gross errors; the final estimate is the least-squares one on the rest,
  // whose covariance (JᵀJ)⁻¹ scaled by the residual variance is exactly what
  // ceres::Covariance computes, so its intervals are honest for the estimate reported.
  void solve_inliers() {
    outlier_.resize(data_.spots.size());
    for (std::size_t s = 0; s < data_.spots.size(); ++s) {
      outlier_[s].assign(data_.spots[s].samples.size(), {false, false, false});
    }
    for (const auto& r : residuals_) {
      if (std::abs(raw_residual(r)) > options_.fit.outlier_threshold * sigma_[r.channel]) {
        outlier_[r.spot][r.sample][r.channel] = true;
        continue;
      }
      inliers_.AddResidualBlock(r.cost, nullptr, blocks_of(r.channel));
    }
    constrain(inliers_);
    solve(options_.fit, solver_, inliers_, solved_);
    summary_.iterations += static_cast<int>(solved_.iterations.size());
    if (solved_.termination_type == ceres::FAILURE) {
      throw std::runtime_error("photochromic fit failed: " + solved_.message);
    }
    // The populations are labelled by their rates: keep "fast" the faster one.
    if (u_[kFastRate] < u_[kSlowRate]) {
      std::swap(u_[kFastRate], u_[kSlowRate]);
      u_[kShare] = -u_[kShare];
    }
  }

  // Residual RMS per channel, with and without the outliers, and the squared whitened inlier
  // residuals (for the variance factor).
  void summarise_residuals() {
    std::array<ResidualGroup, kChannels> groups;
    std::array<double, kChannels> sum_all{}, sum_in{};
    for (const auto& r : residuals_) {
      const double e = raw_residual(r);
      auto& g = groups[r.channel];
      ++g.count;
      sum_all[r.channel] += e * e;
      if (outlier_[r.spot][r.sample][r.channel]) {
        ++g.outliers;
        continue;
      }
      sum_in[r.channel] += e * e;
      inlier_norms_.push_back(e * e / (sigma_[r.channel] * sigma_[r.channel]));
    }
    for (int c = 0; c < kChannels; ++c) {
      if (!data_.channels[c]) continue;
      auto& g = groups[c];
      g.name = kChannelName[c];
      g.unit = std::string(observable_unit(observable_));
      g.sigma = sigma_[c];
      g.rms_all = std::sqrt(sum_all[c] / static_cast<double>(std::max<std::size_t>(g.count, 1)));
      g.rms_inliers = std::sqrt(
          sum_in[c] / static_cast<double>(std::max<std::size_t>(g.count - g.outliers, 1)));
      summary_.residuals.push_back(g);
      summary_.residual_count += g.count;
      summary_.outlier_count += g.outliers;
    }
  }

  // The estimates' natural values, the initial cost, and standard errors, intervals,
  // correlations and conditioning from the inlier problem.
  void compute_uncertainty() {
    for (int i = 0; i < kParameterCount; ++i) {
      if (estimates_[i].fitted) estimates_[i].value = to_natural(estimates_[i].transform, u_[i]);
    }
    summary_.parameters = estimates_;
    std::vector<double*> blocks;
    for (int i = 0; i < kParameterCount; ++i) blocks.push_back(&u_[i]);
    int fitted = 0;
    for (const auto& e : estimates_) fitted += e.fitted ? 1 : 0;
    // The starting point's cost on the same terms as the final one (noise scales, inliers).
    {
      const auto fitted_u = u_;
      u_ = start_;
      inliers_.Evaluate(ceres::Problem::EvaluateOptions(), &summary_.initial_cost, nullptr, nullptr,
                        nullptr);
      u_ = fitted_u;
    }
    // Least squares: the variance factor is the reduced χ² of the whitened inlier residuals.
    analyse_uncertainty(inliers_, blocks, options_.fit,
                        robust_variance_factor(nullptr, inlier_norms_, 1, fitted), summary_);
  }

  // The last solve, the data and the notes; a parameter on its search bound makes the fit
  // ill-conditioned.
  void describe_solve() {
    summary_.final_cost = solved_.final_cost;
    summary_.termination = ceres::TerminationTypeToString(solved_.termination_type);
    summary_.converged = solved_.termination_type == ceres::CONVERGENCE;
    summary_.solver_report = solved_.FullReport();
    summary_.data = data_.description + ": " + std::to_string(data_.spots.size()) + " spots, " +
                    std::to_string(data_.observation_count()) + " values (" +
                    std::string(observable_unit(observable_)) + ")";
    summary_.sources = data_.sources;
    if (data_.saturated > 0) {
      summary_.notes.push_back(std::to_string(data_.saturated) +
                               " clipped 8-bit values (0 or 255) were left out");
    }
    summary_.notes.push_back(
        "temperature dependence not fitted: the rates are reference rates at the prior's "
        "reference temperature (" +
        report_number(prior_.reference_temperature) + " K)");
    if (!summary_.converged) {
      summary_.notes.push_back("the solver stopped before converging (" + summary_.termination +
                               "): " + solved_.message);
    }
    for (int i = 0; i < kParameterCount; ++i) {
      if (!estimates_[i].fitted) continue;
      const double margin = 1e-6 * (bounds_[i].second - bounds_[i].first);
      if (u_[i] < bounds_[i].first + margin || u_[i] > bounds_[i].second - margin) {
        summary_.ill_conditioned = true;
        summary_.conditioning = "ILL-CONDITIONED: " + estimates_[i].name +
                                " ended on its search bound; " + summary_.conditioning;
      }
    }
  }

  // The prior with the fitted values, the summary, and the predictions for plots and checks.
  PhotochromicFit result() {
    PhotochromicFit fit;
    fit.observable = observable_;
    fit.material = prior_;
    fit.material.colouring_per_irradiance = estimates_[kColouring].value;
    fit.material.fast_share = estimates_[kShare].value;
    fit.material.fast_fading_rate = estimates_[kFastRate].value;
    fit.material.slow_fading_rate = estimates_[kSlowRate].value;
    fit.material.fatigue_per_conversion = estimates_[kFatigue].value;
    for (int c = 0; c < kChannels; ++c) {
      fit.material.white_reflectance[c] = estimates_[kWhite + c].value;
      fit.material.coloured_density[c] = estimates_[kDensity + c].value;
    }
    for (std::size_t s = 0; s < data_.spots.size(); ++s) {
      fit.spots.push_back(prediction(s, fit.material));
    }
    fit.summary = std::move(summary_);
    return fit;
  }

  // Data and model of spot s at its samples.
  SpotPrediction prediction(std::size_t s, const photochromic::PhotochromicMaterial& material) {
    const auto& spot = data_.spots[s];
    const auto x = trajectories_[s]->coloured_fractions(u_.data());
    SpotPrediction p;
    p.spot = spot.name;
    for (std::size_t i = 0; i < spot.samples.size(); ++i) {
      const auto& sample = spot.samples[i];
      p.time.push_back(sample.time);
      p.irradiance.push_back(spot.irradiance_at(sample.time));
      p.coloured.push_back(x[i]);
      std::array<double, kChannels> obs{}, pred{};
      for (int c = 0; c < kChannels; ++c) {
        obs[c] = sample.observed[c] ? sample.value[c] : kNaN;
        pred[c] = data_.channels[c]
                      ? predict_observation(observable_, material.white_reflectance[c],
                                            material.coloured_density[c], x[i])
                      : kNaN;
      }
      p.observed.push_back(obs);
      p.predicted.push_back(pred);
    }
    p.outlier = outlier_[s];
    return p;
  }

  const FloorData& data_;
  const photochromic::PhotochromicMaterial& prior_;
  const PhotochromicFitOptions& options_;
  const FloorObservable observable_;
  const bool density_data_;

  // Parameters on the internal scale (one Ceres block each), what they are, and their bounds.
  std::array<double, kParameterCount> u_{};
  std::vector<ParameterEstimate> estimates_;
  std::array<std::pair<double, double>, kParameterCount> bounds_;
  std::array<double, kParameterCount> start_{};  // before the starting points' scaling

  std::vector<std::unique_ptr<SpotTrajectory>> trajectories_;
  std::array<double, kChannels> sigma_{};  // noise scale per channel, in the data's unit
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;
  std::vector<Residual> residuals_;
  std::unique_ptr<ceres::LossFunction> loss_;
  ceres::Problem problem_{unowned_functions()};  // robust loss, every residual
  ceres::Problem inliers_{unowned_functions()};  // no loss, the residuals that are not outliers
  std::vector<std::vector<std::array<bool, kChannels>>> outlier_;  // [spot][sample][channel]
  std::vector<double> inlier_norms_;                               // squared whitened residuals

  const ceres::Solver::Options solver_;
  ceres::Solver::Summary solved_;  // of the latest solve
  FitSummary summary_;
};

}  // namespace

PhotochromicFit fit_photochromic(const FloorData& data,
                                 const photochromic::PhotochromicMaterial& prior,
                                 const PhotochromicFitOptions& options) {
  check_inputs(data, prior, options);
  const auto started = std::chrono::steady_clock::now();
  PhotochromicFitter fitter(data, prior, options);
  PhotochromicFit fit = fitter.run();
  fit.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return fit;
}

std::string material_xml(const PhotochromicFit& fit, const FloorData& data,
                         const std::string& prior_file) {
  const auto& m = fit.material;
  const auto& s = fit.summary;
  auto num = [](double v) { return report_number(v, 10); };
  auto estimate = [&](std::string_view name) -> std::string {
    const ParameterEstimate* p = s.find(name);
    if (p == nullptr) return "";
    if (!p->fitted) return std::string(name) + ": " + p->note;
    return std::string(name) + " = " + report_number(p->value, 6) + " +/- " +
           report_number(p->standard_error, 3) + " " + p->unit + " (" +
           report_number(100 * s.confidence, 3) + " %: " + report_number(p->lower, 5) + " to " +
           report_number(p->upper, 5) + ")";
  };
  std::ostringstream c;  // provenance comment
  c << "provenance: habanero calibrate photochromic\n";
  c << "data: " << s.data << "\n";
  for (const auto& src : data.sources) c << "  " << src << "\n";
  c << "prior: " << prior_file;
  // The prior's bytes, as the data's: a model file can change under the same name.
  if (std::ifstream in(prior_file, std::ios::binary); in) {
    std::ostringstream bytes;
    bytes << in.rdbuf();
    c << " (FNV-1a 0x" << core::hex64(core::fnv1a64(bytes.str())) << ")";
  }
  c << " (starting values; arrhenius, detection and the parameters held come from it)\n";
  c << "fit: " << s.brief_report() << "\n";
  c << "residuals (data units):\n";
  for (const auto& g : s.residuals) {
    c << "  " << g.name << ": RMS " << report_number(g.rms_all, 4) << ", without outliers "
      << report_number(g.rms_inliers, 4) << ", noise sigma " << report_number(g.sigma, 4) << " "
      << g.unit << "; " << g.outliers << " outliers of " << g.count << "\n";
  }
  c << "parameters (standard errors by the delta method from ceres::Covariance on the inliers):\n";
  for (const auto& p : s.parameters) c << "  " << estimate(p.name) << "\n";
  c << "strong correlations (|r| > 0.9):";
  bool any = false;
  for (std::size_t a = 0; a < s.correlated.size(); ++a) {
    for (std::size_t b = a + 1; b < s.correlated.size(); ++b) {
      const double r = s.correlation(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
      if (std::abs(r) > 0.9) {
        c << "\n  " << s.parameters[s.correlated[a]].name << " ~ "
          << s.parameters[s.correlated[b]].name << ": " << report_number(r, 3);
        any = true;
      }
    }
  }
  c << (any ? "\n" : (s.covariance_available ? " none\n" : " not available\n"));
  c << "conditioning: condition number " << report_number(s.condition_number, 4) << ", "
    << s.conditioning << "\n";
  for (const auto& n : s.notes) c << "note: " << n << "\n";

  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n";
  x << "<!-- " << comment_safe(c.str()) << "-->\n";
  x << "<material name=\"" << m.name << "\">\n";
  x << "  <!-- " << comment_safe(estimate("colouring.per_irradiance")) << " -->\n";
  x << "  <colouring per_irradiance=\"" << num(m.colouring_per_irradiance) << "\"/>\n";
  x << "  <!-- " << comment_safe(estimate("fading.fast_share")) << "\n       "
    << comment_safe(estimate("fading.fast_rate")) << "\n       "
    << comment_safe(estimate("fading.slow_rate")) << " -->\n";
  x << "  <fading fast_share=\"" << num(m.fast_share) << "\" fast_rate=\""
    << num(m.fast_fading_rate) << "\" slow_rate=\"" << num(m.slow_fading_rate) << "\"/>\n";
  x << "  <!-- Not fitted: copied from the prior. -->\n";
  x << "  <arrhenius enabled=\"" << (m.arrhenius ? "true" : "false")
    << "\" fast_activation_energy=\"" << num(m.fast_activation_energy)
    << "\" slow_activation_energy=\"" << num(m.slow_activation_energy)
    << "\"\n             reference_temperature=\"" << num(m.reference_temperature)
    << "\" temperature=\"" << num(m.temperature) << "\"/>\n";
  x << "  <!-- " << comment_safe(estimate("fatigue.per_conversion")) << " -->\n";
  x << "  <fatigue per_conversion=\"" << num(m.fatigue_per_conversion) << "\"/>\n";
  x << "  <appearance>\n";
  x << "    <!-- " << comment_safe(estimate("appearance.white.r")) << "\n         "
    << comment_safe(estimate("appearance.white.g")) << "\n         "
    << comment_safe(estimate("appearance.white.b")) << " -->\n";
  x << "    <white r=\"" << num(m.white_reflectance[0]) << "\" g=\"" << num(m.white_reflectance[1])
    << "\" b=\"" << num(m.white_reflectance[2]) << "\"/>\n";
  x << "    <!-- " << comment_safe(estimate("appearance.density.r")) << "\n         "
    << comment_safe(estimate("appearance.density.g")) << "\n         "
    << comment_safe(estimate("appearance.density.b")) << " -->\n";
  x << "    <density r=\"" << num(m.coloured_density[0]) << "\" g=\"" << num(m.coloured_density[1])
    << "\" b=\"" << num(m.coloured_density[2]) << "\"/>\n";
  x << "  </appearance>\n";
  x << "  <!-- Camera side, not fitted: copied from the prior. -->\n";
  x << "  <detection green_drop=\"" << num(m.detection_green_drop) << "\"/>\n";
  x << "</material>\n";
  return x.str();
}

void write_material(const std::filesystem::path& path, const PhotochromicFit& fit,
                    const FloorData& data, const std::string& prior_file) {
  const std::string text = material_xml(fit, data, prior_file);
  // The simulator must accept what is written: load it back first.
  photochromic::load_photochromic_material(core::ModelDocument::parse(text, path.string()));
  core::AtomicFile out(path);
  out.stream() << text;
  out.commit();
}

}  // namespace habanero::calibration
