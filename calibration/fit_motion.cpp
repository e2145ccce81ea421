#include "calibration/fit_motion.h"

#include <tinyxml2.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/model.h"
#include "robots/epuck/epuck_model.h"

namespace habanero::calibration {

namespace {

enum Index { kSpeedFactor = 0, kSeparation, kTimeConstant, kSlip, kParameterCount };
using Jet = ceres::Jet<double, kParameterCount>;
constexpr double kTwoPi = 2 * std::numbers::pi;

double wrap(double angle) { return std::remainder(angle, kTwoPi); }

// Where the model restarts from an observed pose: window k predicts samples
// (start[k], start[k+1]] from the pose observed at start[k].
std::vector<int> window_starts(const TrackedRobot& robot, const std::vector<bool>& glitch,
                               double window) {
  const int n = static_cast<int>(robot.poses.size());
  std::vector<int> starts;
  int s = 0;
  while (s < n - 1 && glitch[s]) ++s;
  while (s < n - 1) {
    starts.push_back(s);
    int e = s + 1;
    while (e < n - 1 && (robot.poses[e].time < robot.poses[s].time + window || glitch[e])) ++e;
    s = e;
  }
  return starts;
}

// The model's poses of one robot at its samples, memoised on the parameter values and shared
// by the robot's residual blocks (see SpotTrajectory in fit_photochromic.cpp for why).
class RobotTrajectory {
 public:
  RobotTrajectory(const TrackedRobot& robot, std::vector<int> starts, double nominal_radius,
                  double max_substep)
      : robot_(robot),
        starts_(std::move(starts)),
        nominal_radius_(nominal_radius),
        max_substep_(max_substep) {
    is_start_.assign(robot_.poses.size(), false);
    for (int s : starts_) is_start_[s] = true;
  }

  const std::vector<bool>& window_start() const { return is_start_; }
  int windows() const { return static_cast<int>(starts_.size()); }
  /// The window whose start is the latest at or before `sample`.
  int window_of(int sample) const {
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), sample);
    return std::max(0, static_cast<int>(it - starts_.begin()) - 1);
  }
  int first_start() const { return starts_.empty() ? 0 : starts_.front(); }

  template <typename T>
  std::array<T, 3> pose(const T* const* p, int sample) {
    return cache_.sample(p, static_cast<std::size_t>(sample),
                         [&](std::vector<std::array<T, 3>>& out) { simulate(p, out); });
  }

  std::vector<std::array<double, 3>> poses(const double* u) {
    const double* p[kParameterCount] = {u + kSpeedFactor, u + kSeparation, u + kTimeConstant,
                                        u + kSlip};
    std::vector<std::array<double, 3>> out;
    simulate<double>(p, out);
    return out;
  }

 private:
  template <typename T>
  void simulate(const T* const* p, std::vector<std::array<T, 3>>& out) const {
    const T scale = to_natural(Transform::kLog, *p[kSpeedFactor]);
    const T separation = to_natural(Transform::kLog, *p[kSeparation]);
    const T tau = to_natural(Transform::kLog, *p[kTimeConstant]);
    const T slip = *p[kSlip];
    const auto& poses = robot_.poses;
    const std::size_t n = poses.size();
    out.assign(n, {T(0.0), T(0.0), T(0.0)});
    // The wheels are taken to run at their commanded speed when the log starts (a log that
    // starts at rest meets this exactly).
    MotionState<T> s{T(poses[0].x), T(poses[0].y), T(poses[0].yaw), scale * poses[0].command_left,
                     scale * poses[0].command_right};
    for (std::size_t i = 0; i + 1 < n; ++i) {
      if (is_start_[i]) {
        s.x = T(poses[i].x);
        s.y = T(poses[i].y);
        s.yaw = T(poses[i].yaw);
      }
      advance_motion(s, scale, separation, tau, slip, poses[i].command_left, poses[i].command_right,
                     poses[i + 1].time - poses[i].time, max_substep_);
      out[i + 1] = {s.x, s.y, s.yaw};
    }
  }

  const TrackedRobot& robot_;
  std::vector<int> starts_;
  std::vector<bool> is_start_;
  double nominal_radius_;
  double max_substep_;
  template <typename T>
  using Poses = std::vector<std::array<T, 3>>;
  TrajectoryCache<kParameterCount, Jet, Poses> cache_;
};

struct PoseResidual {
  RobotTrajectory* trajectory;
  int sample;
  double x, y, yaw;
  const double* sigma_position;  // m
  const double* sigma_yaw;       // rad

  template <typename T>
  bool operator()(const T* factor, const T* separation, const T* tau, const T* slip,
                  T* residual) const {
    const T* p[kParameterCount] = {factor, separation, tau, slip};
    const std::array<T, 3> pose = trajectory->pose<T>(p, sample);
    residual[0] = (pose[0] - x) / *sigma_position;
    residual[1] = (pose[1] - y) / *sigma_position;
    T d = pose[2] - yaw;
    d -= kTwoPi * std::round(value_of(d) / kTwoPi);  // the nearest turn, as a constant
    residual[2] = d / *sigma_yaw;
    return true;
  }
};

std::string comment_safe(std::string s) {
  for (std::size_t p; (p = s.find("--")) != std::string::npos;) s.replace(p, 2, "- -");
  return s;
}

}  // namespace

std::vector<std::string> MotionFitOptions::validate() const {
  auto problems = fit.validate();
  if (!(window > 0)) problems.push_back("window = " + report_number(window) + ": must be > 0");
  if (!(max_substep > 0)) {
    problems.push_back("max_substep = " + report_number(max_substep) + ": must be > 0");
  }
  if (!(min_time_constant > 0)) {
    problems.push_back("min_time_constant = " + report_number(min_time_constant) + ": must be > 0");
  }
  return problems;
}

namespace {

// The tracker's noise from second differences: x_i − (x_{i−1} + x_{i+1})/2 has variance
// 1.5 σ² plus the motion's curvature, which is small at tracker rates; gross tracker errors
// stand out against it and do not start a prediction window.
constexpr double kPositionFloor = 1e-5;  // m: below any tracker's resolution
constexpr double kYawFloor = 1e-4;       // rad

struct TrackerNoise {
  double position = 0.0;  ///< m
  double yaw = 0.0;       ///< rad
};

std::array<double, 3> second_difference(const std::vector<TrackedPose>& p, std::size_t i) {
  return {p[i].x - 0.5 * (p[i - 1].x + p[i + 1].x), p[i].y - 0.5 * (p[i - 1].y + p[i + 1].y),
          0.5 * (wrap(p[i].yaw - p[i - 1].yaw) - wrap(p[i + 1].yaw - p[i].yaw))};
}

TrackerNoise tracker_noise(const TrackingData& data) {
  std::vector<double> dev_position, dev_yaw;
  for (const auto& robot : data.robots) {
    const auto& p = robot.poses;
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
      const auto d = second_difference(p, i);
      dev_position.push_back(d[0]);
      dev_position.push_back(d[1]);
      dev_yaw.push_back(d[2]);
    }
  }
  return {std::max(robust_sigma(dev_position) / std::sqrt(1.5), kPositionFloor),
          std::max(robust_sigma(dev_yaw) / std::sqrt(1.5), kYawFloor)};
}

// Each robot's model trajectory, its prediction windows starting at poses that are not tracker
// glitches (8 sigmas of second difference off); counts the glitches.
std::vector<std::unique_ptr<RobotTrajectory>> make_trajectories(const TrackingData& data,
                                                                const TrackerNoise& noise,
                                                                const MotionFitOptions& options,
                                                                double nominal_radius,
                                                                std::size_t& glitches) {
  constexpr double kGlitch = 8.0;  // sigmas of second difference that mark a tracker glitch
  std::vector<std::unique_ptr<RobotTrajectory>> trajectories;
  for (const auto& robot : data.robots) {
    const auto& p = robot.poses;
    std::vector<bool> glitch(p.size(), false);
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
      const auto d = second_difference(p, i);
      const double limit = kGlitch * std::sqrt(1.5);
      glitch[i] = std::abs(d[0]) > limit * noise.position ||
                  std::abs(d[1]) > limit * noise.position || std::abs(d[2]) > limit * noise.yaw;
      glitches += glitch[i] ? 1 : 0;
    }
    trajectories.push_back(std::make_unique<RobotTrajectory>(
        robot, window_starts(robot, glitch, options.window), nominal_radius, options.max_substep));
  }
  return trajectories;
}

// Data and model of one robot at its poses (the model NaN where a window starts).
RobotPrediction prediction(const TrackedRobot& robot, RobotTrajectory& trajectory,
                           const std::vector<bool>& outlier, const double* u) {
  const auto model = trajectory.poses(u);
  RobotPrediction p;
  p.robot = robot.name;
  p.window_start = trajectory.window_start();
  p.outlier = outlier;
  for (std::size_t i = 0; i < robot.poses.size(); ++i) {
    const auto& pose = robot.poses[i];
    p.time.push_back(pose.time);
    p.observed.push_back({pose.x, pose.y, pose.yaw});
    const bool predicted = static_cast<int>(i) > trajectory.first_start() && !p.window_start[i];
    p.predicted.push_back(predicted ? model[i] : std::array<double, 3>{kNaN, kNaN, kNaN});
  }
  return p;
}

// Fewer predicted poses than this are all inliers (select_inliers()).
constexpr std::size_t kMinResidualsForOutliers = 10;

void check_inputs(const TrackingData& data, double nominal_radius, double nominal_separation,
                  const MotionFitOptions& options) {
  if (const auto problems = options.validate(); !problems.empty()) {
    std::string message = "motion fit options:";
    for (const auto& p : problems) message += "\n  " + p;
    throw core::UsageError(message);
  }
  if (!(nominal_radius > 0) || !(nominal_separation > 0)) {
    throw core::UsageError("motion fit: nominal wheel radius and separation must be > 0");
  }
  if (data.robots.empty()) throw core::UsageError(data.description + ": no robots to fit");
}

// One pooled motion fit, step by step (run() says the order). The Ceres problems hold pointers
// into the parameters u_ and the noise scales noise_, so a fitter is neither copied nor moved.
class MotionFitter {
 public:
  MotionFitter(const TrackingData& data, double nominal_radius, double nominal_separation,
               const MotionFitOptions& options)
      : data_(data),
        nominal_radius_(nominal_radius),
        nominal_separation_(nominal_separation),
        options_(options),
        estimates_(kParameterCount),
        blocks_{&u_[kSpeedFactor], &u_[kSeparation], &u_[kTimeConstant], &u_[kSlip]},
        loss_(make_loss(options.fit)),
        solver_(solver_options(options.fit)) {
    summary_.title = "Motion fit";
  }
  MotionFitter(const MotionFitter&) = delete;
  MotionFitter& operator=(const MotionFitter&) = delete;

  MotionFit run() {
    noise_ = tracker_noise(data_);
    trajectories_ = make_trajectories(data_, noise_, options_, nominal_radius_, glitches_);
    define_parameters();
    add_residual_blocks();
    bound(problem_);
    solve_from_starting_points();
    reestimate_noise_and_solve();
    select_inliers();
    solve_inliers();
    summarise_residuals();
    compute_uncertainty();
    describe_solve();
    return result();
  }

 private:
  // One residual block: a predicted pose of a robot.
  struct Residual {
    int robot, sample;
    ceres::CostFunction* cost;
  };

  void define(int i, std::string name, std::string unit, Transform t, double natural,
              std::string note) {
    u_[i] = define_parameter(estimates_[i], std::move(name), std::move(unit), t, natural, true,
                             std::move(note));
  }

  void define_parameters() {
    // The names are the robot model's (models/epuck.xml): the fit file's paths are epuck.NAME.
    define(kSpeedFactor, "motor.speed_factor", "", Transform::kLog, 1.0, "");
    define(kSeparation, "wheels.separation", "m", Transform::kLog, nominal_separation_, "");
    define(kTimeConstant, "motor.time_constant", "s", Transform::kLog, 0.03, "");
    define(kSlip, "motor.lateral_slip", "s", Transform::kIdentity, 0.0, "");
  }

  // One residual block of 3 per predicted pose, in the robust problem that is solved. Cost
  // functions are shared with the inlier problem (select_inliers()), so neither problem owns
  // them.
  void add_residual_blocks() {
    for (std::size_t r = 0; r < data_.robots.size(); ++r) {
      const auto& poses = data_.robots[r].poses;
      for (int i = trajectories_[r]->first_start() + 1; i < static_cast<int>(poses.size()); ++i) {
        // A window's start pose is its initial condition, not a residual: each observation's
        // noise then enters exactly one window (one cluster of the covariance).
        if (trajectories_[r]->window_start()[i]) continue;
        costs_.push_back(std::make_unique<ceres::AutoDiffCostFunction<PoseResidual, 3, 1, 1, 1, 1>>(
            new PoseResidual{trajectories_[r].get(), i, poses[i].x, poses[i].y, poses[i].yaw,
                             &noise_.position, &noise_.yaw}));
        residuals_.push_back({static_cast<int>(r), i, costs_.back().get()});
      }
    }
    // Each residual block gives 3 numbers for 4 parameters: fewer than 2 blocks cannot determine
    // them (a log of 3 poses with a window start in the middle has 1).
    if (residuals_.size() < 2) {
      throw core::UsageError(data_.description + ": " + std::to_string(data_.pose_count()) +
                             " poses leave " + std::to_string(residuals_.size()) +
                             " predicted pose(s) to compare with the model (window starts and "
                             "tracker glitches are not compared); the motion fit needs at least "
                             "2: record more poses");
    }
    for (const auto& r : residuals_) problem_.AddResidualBlock(r.cost, loss_.get(), blocks_);
  }

  void bound(ceres::Problem& p) {
    // Below a tenth of a millisecond no tracker sees the lag; the bound keeps the search from
    // running off to −∞ on the log scale when the data say "no lag".
    p.SetParameterLowerBound(&u_[kTimeConstant], 0, std::log(options_.min_time_constant));
    // Far outside any e-puck, against overflow on wild trial steps.
    // The robot model's admissible values (robots/epuck/epuck_model.cpp): a fit outside them
    // would write a model no run can load.
    p.SetParameterUpperBound(&u_[kTimeConstant], 0, std::log(2.0));
    p.SetParameterLowerBound(&u_[kSpeedFactor], 0, std::log(0.25));
    p.SetParameterUpperBound(&u_[kSpeedFactor], 0, std::log(4.0));
    p.SetParameterLowerBound(&u_[kSeparation], 0, std::log(0.01));
    p.SetParameterUpperBound(&u_[kSeparation], 0, std::log(0.4));
    p.SetParameterLowerBound(&u_[kSlip], 0, -0.1);
    p.SetParameterUpperBound(&u_[kSlip], 0, 0.1);
  }

  double solve_robust() {
    solve(options_.fit, solver_, problem_, solved_);
    summary_.iterations += static_cast<int>(solved_.iterations.size());
    return solved_.final_cost;
  }

  // Two starting lags, short and long: the cost is flat in the lag where it is far below the
  // command periods, and a start in the wrong basin can stall.
  void solve_from_starting_points() {
    start_ = u_;
    auto best = u_;
    double best_cost = std::numeric_limits<double>::infinity();
    const double lags[] = {0.03, 0.3};
    for (std::size_t k = 0; k < std::size(lags); ++k) {
      u_ = start_;
      u_[kTimeConstant] = std::log(lags[k]);
      const double cost = solve_robust();
      if (solved_.termination_type != ceres::FAILURE && cost < best_cost) {
        best_cost = cost;
        best = u_;
      }
    }
    summary_.starts = static_cast<int>(std::size(lags));
    u_ = best;
  }

  // The residual of block r in m, m and rad (not whitened).
  std::array<double, 3> raw_residual(const Residual& r) const {
    std::array<double, 3> e{};
    r.cost->Evaluate(blocks_.data(), e.data(), nullptr);
    return std::array<double, 3>{e[0] * noise_.position, e[1] * noise_.position, e[2] * noise_.yaw};
  }

  // The noise scales from the residuals of the best fit instead of the second differences,
  // then solve again.
  void reestimate_noise_and_solve() {
    for (int round = 0; round < 2; ++round) {
      std::vector<double> position, yaw;
      for (const auto& r : residuals_) {
        const auto e = raw_residual(r);
        position.push_back(e[0]);
        position.push_back(e[1]);
        yaw.push_back(e[2]);
      }
      noise_.position = std::max(robust_sigma(position), kPositionFloor);
      noise_.yaw = std::max(robust_sigma(yaw), kYawFloor);
      solve_robust();
    }
  }

  // Outliers by the robust fit, then least squares on the inliers (as in the photochromic
  // fit): the covariance then belongs to the estimate reported. The inliers go into the
  // inlier problem, each with its cluster: its robot's prediction window.
  void select_inliers() {
    std::vector<int> cluster_offset;
    for (const auto& t : trajectories_) {
      cluster_offset.push_back(clusters_.count);
      clusters_.count += t->windows();
    }
    outlier_.resize(data_.robots.size());
    for (std::size_t r = 0; r < data_.robots.size(); ++r) {
      outlier_[r].assign(data_.robots[r].poses.size(), false);
    }
    for (const auto& r : residuals_) {
      const auto e = raw_residual(r);
      const double worst =
          std::max({std::abs(e[0]) / noise_.position, std::abs(e[1]) / noise_.position,
                    std::abs(e[2]) / noise_.yaw});
      // The robust scale of a handful of residuals says nothing about outliers (a 3-pose log's
      // 2 residuals were both "outliers" of their own scale): a short log keeps every pose.
      if (residuals_.size() >= kMinResidualsForOutliers && worst > options_.fit.outlier_threshold) {
        outlier_[r.robot][r.sample] = true;
        continue;
      }
      clusters_.blocks.push_back(inliers_.AddResidualBlock(r.cost, nullptr, blocks_));
      clusters_.cluster.push_back(cluster_offset[r.robot] +
                                  trajectories_[r.robot]->window_of(r.sample));
    }
    if (clusters_.blocks.size() < 2) {
      throw core::UsageError(
          data_.description + ": " + std::to_string(clusters_.blocks.size()) + " of " +
          std::to_string(residuals_.size()) +
          " predicted poses are inliers (the others are more than " +
          report_number(options_.fit.outlier_threshold) +
          " robust sigmas off the model); the motion fit needs at least 2: record more poses");
    }
  }

  void solve_inliers() {
    bound(inliers_);
    solve(options_.fit, solver_, inliers_, solved_);
    summary_.iterations += static_cast<int>(solved_.iterations.size());
    if (solved_.termination_type == ceres::FAILURE) {
      throw std::runtime_error("motion fit failed: " + solved_.message);
    }
  }

  // Residual RMS of positions and headings, with and without the outliers.
  void summarise_residuals() {
    ResidualGroup position{"position", "m", noise_.position};
    ResidualGroup heading{"heading", "rad", noise_.yaw};
    double sum_position = 0, sum_position_in = 0, sum_yaw = 0, sum_yaw_in = 0;
    for (const auto& r : residuals_) {
      const auto e = raw_residual(r);
      position.count += 2;
      heading.count += 1;
      sum_position += e[0] * e[0] + e[1] * e[1];
      sum_yaw += e[2] * e[2];
      if (outlier_[r.robot][r.sample]) {
        position.outliers += 2;
        heading.outliers += 1;
        continue;
      }
      sum_position_in += e[0] * e[0] + e[1] * e[1];
      sum_yaw_in += e[2] * e[2];
    }
    auto rms = [](double sum, std::size_t n) {
      return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(n, 1)));
    };
    position.rms_all = rms(sum_position, position.count);
    position.rms_inliers = rms(sum_position_in, position.count - position.outliers);
    heading.rms_all = rms(sum_yaw, heading.count);
    heading.rms_inliers = rms(sum_yaw_in, heading.count - heading.outliers);
    summary_.residuals = {position, heading};
    summary_.residual_count = position.count + heading.count;
    summary_.outlier_count = position.outliers + heading.outliers;
  }

  // The estimates' natural values, the initial cost, and standard errors, intervals,
  // correlations and conditioning from the inlier problem.
  void compute_uncertainty() {
    for (int i = 0; i < kParameterCount; ++i) {
      estimates_[i].value = to_natural(estimates_[i].transform, u_[i]);
    }
    summary_.parameters = estimates_;
    // Windows share their start pose, so residuals are correlated inside a window: the
    // cluster-robust covariance accounts for it (and for unmodelled wheel noise within a window).
    {
      const auto fitted_u = u_;
      u_ = start_;
      inliers_.Evaluate(ceres::Problem::EvaluateOptions(), &summary_.initial_cost, nullptr, nullptr,
                        nullptr);
      u_ = fitted_u;
    }
    analyse_uncertainty(inliers_, blocks_, options_.fit, kNaN, summary_, &clusters_);
  }

  // The last solve, the data and the notes; a lag on its lower bound makes the fit
  // ill-conditioned.
  void describe_solve() {
    summary_.final_cost = solved_.final_cost;
    summary_.termination = ceres::TerminationTypeToString(solved_.termination_type);
    summary_.converged = solved_.termination_type == ceres::CONVERGENCE;
    summary_.solver_report = solved_.FullReport();
    summary_.data = data_.description + ": " + std::to_string(data_.robots.size()) + " robots, " +
                    std::to_string(data_.pose_count()) + " poses";
    summary_.sources = data_.sources;
    summary_.notes.push_back("commands are taken as m/s at the nominal wheel radius " +
                             report_number(nominal_radius_) + " m");
    if (residuals_.size() < kMinResidualsForOutliers) {
      summary_.notes.push_back("only " + std::to_string(residuals_.size()) +
                               " predicted poses: too few to tell outliers, all are used");
    }
    summary_.notes.push_back("prediction windows of " + report_number(options_.window) +
                             " s restart from observed poses; " + std::to_string(glitches_) +
                             " tracker glitches were not used as window starts");
    if (u_[kTimeConstant] <= std::log(options_.min_time_constant) + 1e-6) {
      summary_.notes.push_back(
          "the motor time constant is at its lower bound " +
          report_number(options_.min_time_constant) +
          " s: the data show no resolvable lag, its interval is not meaningful");
      summary_.ill_conditioned = true;
      summary_.conditioning =
          "ILL-CONDITIONED: motor.time_constant at its bound; " + summary_.conditioning;
    }
    if (!summary_.converged) {
      summary_.notes.push_back("the solver stopped before converging (" + summary_.termination +
                               "): " + solved_.message);
    }
  }

  // The fitted parameters, the summary, and each robot's data and model.
  MotionFit result() {
    MotionFit fit;
    fit.nominal_radius = nominal_radius_;
    fit.nominal_separation = nominal_separation_;
    fit.parameters = {estimates_[kSpeedFactor].value, estimates_[kSeparation].value,
                      estimates_[kTimeConstant].value, estimates_[kSlip].value};
    for (std::size_t r = 0; r < data_.robots.size(); ++r) {
      fit.robots.push_back(prediction(data_.robots[r], *trajectories_[r], outlier_[r], u_.data()));
    }
    fit.summary = std::move(summary_);
    return fit;
  }

  const TrackingData& data_;
  const double nominal_radius_;
  const double nominal_separation_;
  const MotionFitOptions& options_;

  TrackerNoise noise_;  // the residuals' whitening scales, re-estimated between solves
  std::size_t glitches_ = 0;
  std::vector<std::unique_ptr<RobotTrajectory>> trajectories_;

  // Parameters on the internal scale (one Ceres block each) and what they are.
  std::array<double, kParameterCount> u_{};
  std::vector<ParameterEstimate> estimates_;
  const std::vector<double*> blocks_;            // every residual block's parameters
  std::array<double, kParameterCount> start_{};  // before the starting lags

  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;
  std::vector<Residual> residuals_;
  std::unique_ptr<ceres::LossFunction> loss_;
  ceres::Problem problem_{unowned_functions()};  // robust loss, every residual
  ceres::Problem inliers_{unowned_functions()};  // no loss, the residuals that are not outliers
  ResidualClusters clusters_;                   // of the inlier problem's blocks
  std::vector<std::vector<bool>> outlier_;      // [robot][pose]

  const ceres::Solver::Options solver_;
  ceres::Solver::Summary solved_;  // of the latest solve
  FitSummary summary_;
};

// One fit of all robots of `data` together (fit_motion adds the per-robot fits).
MotionFit fit_pooled(const TrackingData& data, double nominal_radius, double nominal_separation,
                     const MotionFitOptions& options) {
  check_inputs(data, nominal_radius, nominal_separation, options);
  const auto started = std::chrono::steady_clock::now();
  MotionFitter fitter(data, nominal_radius, nominal_separation, options);
  MotionFit fit = fitter.run();
  fit.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return fit;
}

}  // namespace

MotionFit fit_motion(const TrackingData& data, double nominal_radius, double nominal_separation,
                     const MotionFitOptions& options) {
  MotionFit fit = fit_pooled(data, nominal_radius, nominal_separation, options);
  if (!options.per_robot || data.robots.size() < 2) return fit;
  // Each robot alone, from the same start: its own geometry and motors. A robot whose poses do
  // not determine a well-conditioned fit is kept out of the spread, with the reason.
  for (const auto& robot : data.robots) {
    TrackingData one;
    one.description = data.description + ", robot " + robot.name;
    one.sources = data.sources;
    one.hash = data.hash;
    one.robots = {robot};
    RobotFit r;
    r.robot = robot.name;
    try {
      MotionFit own = fit_pooled(one, nominal_radius, nominal_separation, options);
      r.parameters = own.parameters;
      r.summary = std::move(own.summary);
      if (!r.summary.converged) {
        r.reason = "the solver did not converge (" + r.summary.termination + ")";
      } else if (r.summary.ill_conditioned) {
        r.reason = r.summary.conditioning;
      } else if (!r.summary.covariance_available) {
        r.reason = "no covariance";
      } else {
        r.used = true;
      }
    } catch (const core::UsageError& e) {
      r.reason = e.what();
    } catch (const std::runtime_error& e) {
      r.reason = e.what();
    }
    fit.per_robot.push_back(std::move(r));
  }
  int used = 0;
  for (const auto& r : fit.per_robot) used += r.used ? 1 : 0;
  fit.summary.notes.push_back(
      "each robot was also fitted alone: " + std::to_string(used) + " of " +
      std::to_string(fit.per_robot.size()) +
      " well-conditioned fits make the robots' spread (the fit file's \"robots\")");
  return fit;
}

std::vector<FitMember> fit_members(const MotionFit& fit) {
  std::vector<FitMember> out;
  for (const auto& r : fit.per_robot) {
    FitMember m;
    m.name = r.robot;
    m.used = r.used;
    m.reason = r.reason;
    if (!r.summary.parameters.empty()) {
      for (int index : fit.summary.correlated) {
        const ParameterEstimate& pooled = fit.summary.parameters[static_cast<std::size_t>(index)];
        const ParameterEstimate* own = r.summary.find(pooled.name);
        m.internal.push_back(own ? to_internal(own->transform, own->value) : kNaN);
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

std::string robot_model_xml(const MotionFit& fit, const std::string& robot_model_text,
                            const std::string& robot_model_file, const TrackingData& data) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(robot_model_text.data(), robot_model_text.size()) != tinyxml2::XML_SUCCESS) {
    throw core::ModelError(robot_model_file + ":" + std::to_string(doc.ErrorLineNum()) +
                           ": broken XML: " + doc.ErrorStr());
  }
  tinyxml2::XMLElement* root = doc.RootElement();
  tinyxml2::XMLElement* wheels = root ? root->FirstChildElement("wheels") : nullptr;
  if (wheels == nullptr) {
    throw core::ModelError(robot_model_file + ":1: robot model has no <wheels> element");
  }
  const auto& s = fit.summary;
  auto estimate = [&](std::string_view name) {
    const ParameterEstimate* p = s.find(name);
    return std::string(name) + " = " + report_number(p->value, 6) + " +/- " +
           report_number(p->standard_error, 3) + " " + p->unit + " (" +
           report_number(100 * s.confidence, 3) + " %: " + report_number(p->lower, 5) + " to " +
           report_number(p->upper, 5) + ")";
  };
  const double old_separation = wheels->DoubleAttribute("separation");
  const std::string old_drive = wheels->Attribute("drive") ? wheels->Attribute("drive") : "contact";
  const std::string old_integration =
      wheels->Attribute("integration") ? wheels->Attribute("integration") : "ode";
  const MotionParameters& f = fit.parameters;
  wheels->SetAttribute("separation", report_number(f.wheel_separation, 10).c_str());
  // The motion model fitted is the contact drive's with exact arcs (docs/physics.md).
  wheels->SetAttribute("drive", "contact");
  wheels->SetAttribute("integration", "arc");
  tinyxml2::XMLElement* motor = root->FirstChildElement("motor");
  if (motor == nullptr) {
    motor = doc.NewElement("motor");
    root->InsertAfterChild(wheels, motor);
  }
  motor->SetAttribute("speed_factor", report_number(f.speed_factor, 10).c_str());
  motor->SetAttribute("time_constant", report_number(f.motor_time_constant, 10).c_str());
  motor->SetAttribute("lateral_slip", report_number(f.lateral_slip, 10).c_str());

  std::ostringstream c;
  c << " provenance: habanero calibrate motion\n";
  c << "     data: " << s.data << "\n";
  for (const auto& src : data.sources) c << "       " << src << "\n";
  c << "     base model: " << robot_model_file << " (everything but wheels separation, drive "
    << "and integration and <motor> is kept from it)\n";
  c << "     fit: " << s.brief_report() << "\n";
  c << "     wheels separation " << report_number(old_separation) << " -> "
    << report_number(f.wheel_separation, 6) << " m; drive " << old_drive
    << " -> contact, integration " << old_integration << " -> arc (the fit's exact motion model)\n";
  for (const auto& p : s.parameters) c << "     " << estimate(p.name) << "\n";
  if (!fit.per_robot.empty()) {
    c << "     each robot alone (the spread a perturbation file draws with <fit "
         "spread=\"robots\">):\n";
    for (const auto& r : fit.per_robot) {
      c << "       " << r.robot << ": ";
      if (r.summary.parameters.empty()) {
        c << "not fitted: " << r.reason << "\n";
        continue;
      }
      c << "speed_factor " << report_number(r.parameters.speed_factor, 6) << ", separation "
        << report_number(r.parameters.wheel_separation, 6) << " m, time_constant "
        << report_number(r.parameters.motor_time_constant, 4) << " s, lateral_slip "
        << report_number(r.parameters.lateral_slip, 4) << " s"
        << (r.used ? "" : " (not in the spread: " + r.reason + ")") << "\n";
    }
  }
  for (const auto& g : s.residuals) {
    c << "     residual " << g.name << ": RMS " << report_number(g.rms_all, 4)
      << ", without outliers " << report_number(g.rms_inliers, 4) << " " << g.unit << "\n";
  }
  c << "     conditioning: condition number " << report_number(s.condition_number, 4) << ", "
    << s.conditioning << " ";
  auto* comment = doc.NewComment(comment_safe(c.str()).c_str());
  // Before the root element, after the declaration and the model's own header comment.
  tinyxml2::XMLNode* before_root = root->PreviousSibling();
  if (before_root) {
    doc.InsertAfterChild(before_root, comment);
  } else {
    doc.InsertFirstChild(comment);
  }
  auto* note = doc.NewComment(comment_safe(" calibrated: " + estimate("wheels.separation") +
                                           ";\n       " + estimate("motor.speed_factor") +
                                           ";\n       " + estimate("motor.time_constant") +
                                           ";\n       " + estimate("motor.lateral_slip") + " ")
                                  .c_str());
  if (tinyxml2::XMLNode* previous = wheels->PreviousSibling()) {
    root->InsertAfterChild(previous, note);
  } else {
    root->InsertFirstChild(note);
  }
  // The base model's comment on <motor> described its old values: replaced by a pointer to the
  // provenance.
  if (tinyxml2::XMLNode* previous = motor->PreviousSibling(); previous && previous->ToComment()) {
    doc.DeleteNode(previous);
  }
  if (tinyxml2::XMLNode* previous = motor->PreviousSibling()) {
    root->InsertAfterChild(previous, doc.NewComment(" <motor>: fitted by habanero calibrate motion "
                                                    "(see the provenance comment above <epuck>) "));
  }
  // Two spaces per level, as the project's model files are written.
  class Printer : public tinyxml2::XMLPrinter {
   protected:
    void PrintSpace(int depth) override {
      for (int i = 0; i < depth; ++i) Write("  ");
    }
  } printer;
  doc.Print(&printer);
  return printer.CStr();
}

void write_robot_model(const std::filesystem::path& path, const MotionFit& fit,
                       const std::filesystem::path& robot_model_file, const TrackingData& data) {
  std::ifstream in(robot_model_file, std::ios::binary);
  if (!in) throw core::UsageError(robot_model_file.string() + ": cannot open robot model");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = robot_model_xml(fit, buffer.str(), robot_model_file.string(), data);
  // The simulator must accept what is written: load it back first.
  try {
    epuck::load_epuck_model(core::ModelDocument::parse(text, path.string()));
  } catch (const core::ModelError& e) {
    throw core::UsageError(data.description + ": the fitted robot model would be invalid, so " +
                           path.string() + " is not written (do the data determine the fit? " +
                           "record more poses):\n" + e.what());
  }
  core::AtomicFile out(path);
  out.stream() << text;
  out.commit();
}

}  // namespace habanero::calibration
