#pragma once
// Fitting the e-puck's motion (docs/sources.md §1) to a tracking log, and writing the fitted wheel
// geometry into a robot model file (the schema of models/epuck.xml).
//
// Model, per robot: each wheel's rim speed u follows the commanded speed c (m/s at the nominal
// radius) through a first-order lag,  du/dt = (s c − u) / τ,  s = r_eff / r_nominal, exactly
// solved over each constant-command interval. The body moves as a differential drive with
// lateral slip:
//     v = (u_l + u_r) / 2,   ω = (u_r − u_l) / b,   v_lat = −k_slip v ω,
//     ẋ = v cos θ − v_lat sin θ,   ẏ = v sin θ + v_lat cos θ,   θ̇ = ω,
// θ in closed form and the position by Simpson's rule on sub-steps.
//
// Why this slip: a longitudinal slip ratio scales both wheels' ground speed exactly as the
// radius does, and turn scrubbing scales ω exactly as the separation does, so neither could be
// told apart from the geometry by any log; what remains identifiable is the sideways skid in
// turns, proportional to the centripetal acceleration v ω (k_slip in seconds: the sideslip
// angle is −k_slip ω).
//
// Residuals: from an observed pose the model predicts the following poses over a window
// (default 1 s) and is compared with them; the next window restarts from the next observed
// pose (which is an initial condition, not a residual), so the unmodelled wheel noise of a
// real robot cannot accumulate into a drift over the whole log. The wheels' speeds (the lag
// state) run on continuously across windows. A window's residuals share its start pose's
// noise, so the covariance is the cluster-robust sandwich with windows as clusters.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/estimation.h"
#include "calibration/fit_file.h"
#include "calibration/motion_data.h"

namespace habanero::calibration {

struct MotionParameters {
  double speed_factor = 1.0;         ///< ground speed per commanded rim speed, r_eff / r_nominal
  double wheel_separation = 0.053;   ///< effective axle length, m
  double motor_time_constant = 0.0;  ///< first-order lag of the wheel speed, s
  double lateral_slip = 0.0;         ///< sideways speed per unit v ω, s
};

struct MotionFitOptions {
  FitOptions fit;
  /// Prediction horizon from each observed pose, s.
  double window = 1.0;
  /// Longest integration sub-step, s.
  double max_substep = 0.005;
  /// The lag is searched above this, s (below it no tracker resolves it).
  double min_time_constant = 1e-4;
  /// With several robots, also fit each robot alone (MotionFit::per_robot).
  bool per_robot = true;
  std::vector<std::string> validate() const;
};

/// Pose and wheel speeds of the motion model.
template <typename T>
struct MotionState {
  T x, y, yaw;    ///< m, m, rad
  T left, right;  ///< wheel rim speeds, m/s
};

/// Advances `s` by dt (s) with commanded speeds (m/s at the nominal radius) held constant.
/// `scale` = r_eff / r_nominal, `separation` m, `tau` s (> 0), `slip` s.
template <typename T>
void advance_motion(MotionState<T>& s, const T& scale, const T& separation, const T& tau,
                    const T& slip, double command_left, double command_right, double dt,
                    double max_substep) {
  using std::cos;
  using std::exp;
  using std::expm1;
  using std::sin;
  if (!(dt > 0)) return;
  const T target_left = scale * command_left;
  const T target_right = scale * command_right;
  const T gap_left = s.left - target_left;  // decays as e^{−t/τ}
  const T gap_right = s.right - target_right;
  const T yaw0 = s.yaw;
  // Heading and velocity at time t into the interval, in closed form.
  auto at = [&](double t, T& yaw, T& vx, T& vy) {
    const T decay = exp(-t / tau);
    const T left = target_left + gap_left * decay;
    const T right = target_right + gap_right * decay;
    const T lag_integral = -tau * expm1(-t / tau);  // ∫₀ᵗ e^{−t'/τ} dt'
    const T turned =
        ((target_right - target_left) * t + (gap_right - gap_left) * lag_integral) / separation;
    yaw = yaw0 + turned;
    const T v = 0.5 * (left + right);
    const T omega = (right - left) / separation;
    const T lateral = -slip * v * omega;
    const T c = cos(yaw), sn = sin(yaw);
    vx = v * c - lateral * sn;
    vy = v * sn + lateral * c;
  };
  const int n = static_cast<int>(std::ceil(dt / max_substep - 1e-9));
  const double h = dt / n;
  T yaw, vx0, vy0, vxm, vym, vx1, vy1;
  at(0.0, yaw, vx0, vy0);
  for (int k = 0; k < n; ++k) {
    at((k + 0.5) * h, yaw, vxm, vym);
    at((k + 1) * h, yaw, vx1, vy1);
    s.x += h / 6.0 * (vx0 + 4.0 * vxm + vx1);
    s.y += h / 6.0 * (vy0 + 4.0 * vym + vy1);
    vx0 = vx1;
    vy0 = vy1;
  }
  s.yaw = yaw;
  const T decay = exp(-dt / tau);
  s.left = target_left + gap_left * decay;
  s.right = target_right + gap_right * decay;
}

/// Model and data of one robot at its poses, for plots and checks.
struct RobotPrediction {
  std::string robot;
  std::vector<double> time;
  std::vector<std::array<double, 3>> observed;   ///< x, y (m), yaw (rad)
  std::vector<std::array<double, 3>> predicted;  ///< NaN at window starts
  std::vector<bool> window_start;
  std::vector<bool> outlier;
};

/// One robot's own fit, from its poses alone (a log with several robots).
struct RobotFit {
  std::string robot;
  /// In the robots' spread: the fit converged, well-conditioned, with a covariance.
  bool used = false;
  std::string reason;  ///< why not used
  MotionParameters parameters;
  FitSummary summary;  ///< empty when the fit failed (reason says why)
};

struct MotionFit {
  MotionParameters parameters;
  double nominal_radius = 0.0;      ///< of the robot model the commands refer to, m
  double nominal_separation = 0.0;  ///< the robot model's, m (starting value)
  FitSummary summary;
  std::vector<RobotPrediction> robots;
  /// With two robots or more, each robot's own fit, in the log's order (the robot-to-robot
  /// spread a perturbation file can draw from: fit_file.h "robots").
  std::vector<RobotFit> per_robot;
};

/// Fits `data`; the nominal radius converts commands to wheel speeds, the nominal geometry
/// is the starting point. Throws core::UsageError for bad options.
MotionFit fit_motion(const TrackingData& data, double nominal_radius, double nominal_separation,
                     const MotionFitOptions& options);

/// The per-robot fits as fit-file members (fit_file.h), in the pooled fit's parameter order.
std::vector<FitMember> fit_members(const MotionFit& fit);

/// `robot_model_text` (an <epuck> document) with the fitted wheels separation and <motor>
/// (speed_factor, time_constant, lateral_slip) written, wheels drive "contact" and integration
/// "arc" (the fit's exact motion model, docs/physics.md), and a provenance comment added;
/// everything else kept. Throws core::ModelError if it has no <wheels> element.
std::string robot_model_xml(const MotionFit& fit, const std::string& robot_model_text,
                            const std::string& robot_model_file, const TrackingData& data);
/// Writes robot_model_xml() atomically after checking that epuck::load_epuck_model accepts it.
void write_robot_model(const std::filesystem::path& path, const MotionFit& fit,
                       const std::filesystem::path& robot_model_file, const TrackingData& data);

}  // namespace habanero::calibration
