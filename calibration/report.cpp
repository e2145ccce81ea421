#include "calibration/report.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <system_error>

#include "calibration/plot.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace habanero::calibration {

namespace {

// BGR.
const cv::Scalar kChannelColour[kChannels] = {{40, 40, 210}, {40, 160, 40}, {210, 90, 30}};
const cv::Scalar kModel(30, 30, 30);
const cv::Scalar kOutlier(0, 0, 255);
const cv::Scalar kUv(250, 225, 238);       // pale violet: UV on
const cv::Scalar kTracked(235, 170, 110);  // light blue: tracker poses
constexpr const char* kChannelName[kChannels] = {"red", "green", "blue"};

void make_directory(const std::filesystem::path& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    throw core::UsageError("cannot create report directory '" + directory.string() + "'" +
                           (ec ? ": " + ec.message() : ""));
  }
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  core::AtomicFile out(path);
  out.stream() << text;
  out.commit();
}

std::string summary_text(const FitSummary& s) {
  return s.brief_report() + "\n\n" + s.full_report();
}

std::string num(double v) { return std::isnan(v) ? "" : report_number(v, 10); }

}  // namespace

std::string file_stem(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.';
    out += safe ? c : '_';
  }
  return out.empty() ? "_" : out;
}

void write_photochromic_report(const std::filesystem::path& directory, const PhotochromicFit& fit) {
  make_directory(directory);
  write_text(directory / "summary.txt", summary_text(fit.summary));

  std::ostringstream csv;
  csv << "# data and model of every value (habanero calibrate photochromic); units: "
      << observable_unit(fit.observable) << "\n";
  csv << "time_s,spot,channel,observed,model,residual,outlier,coloured_fraction\n";
  for (const auto& spot : fit.spots) {
    for (std::size_t i = 0; i < spot.time.size(); ++i) {
      for (int c = 0; c < kChannels; ++c) {
        if (std::isnan(spot.observed[i][c])) continue;
        csv << num(spot.time[i]) << "," << spot.spot << ","
            << "rgb"[c] << "," << num(spot.observed[i][c]) << "," << num(spot.predicted[i][c])
            << "," << num(spot.observed[i][c] - spot.predicted[i][c]) << ","
            << (spot.outlier[i][c] ? 1 : 0) << "," << num(spot.coloured[i]) << "\n";
      }
    }
  }
  write_text(directory / "fit.csv", csv.str());

  const std::string unit(observable_unit(fit.observable));
  for (const auto& spot : fit.spots) {
    std::vector<PlotBand> bands;
    for (std::size_t i = 0; i < spot.time.size(); ++i) {
      if (spot.irradiance[i] > 0 && i + 1 < spot.time.size()) {
        bands.push_back({spot.time[i], spot.time[i + 1], kUv});
      }
    }
    std::vector<PlotPanel> panels;
    PlotPanel residual{"residuals (data - model); crosses: outliers (on the edge if off scale)",
                       "time, s",
                       unit,
                       {},
                       bands,
                       true,
                       false};
    for (int c = 0; c < kChannels; ++c) {
      std::vector<double> obs, model, res, out;
      bool any = false;
      for (std::size_t i = 0; i < spot.time.size(); ++i) {
        obs.push_back(spot.observed[i][c]);
        model.push_back(spot.predicted[i][c]);
        const double r = spot.observed[i][c] - spot.predicted[i][c];
        res.push_back(spot.outlier[i][c] ? kNaN : r);
        out.push_back(spot.outlier[i][c] ? r : kNaN);
        any = any || !std::isnan(spot.observed[i][c]);
      }
      if (!any) continue;
      PlotPanel p{"spot " + spot.spot + ", " + kChannelName[c] + " (shaded: UV on)",
                  "time, s",
                  unit,
                  {},
                  bands,
                  false,
                  false};
      p.series.push_back({spot.time, obs, kChannelColour[c], PlotSeries::Style::kDots, "data"});
      p.series.push_back({spot.time, model, kModel, PlotSeries::Style::kLine, "model"});
      panels.push_back(std::move(p));
      residual.series.push_back(
          {spot.time, res, kChannelColour[c], PlotSeries::Style::kDots, kChannelName[c]});
      residual.series.push_back(
          {spot.time, out, kOutlier, PlotSeries::Style::kCrosses, "", /*sets_range=*/false});
    }
    PlotPanel coloured{"model coloured fraction x", "time, s", "x", {}, bands, false, false};
    coloured.series.push_back(
        {spot.time, spot.coloured, kModel, PlotSeries::Style::kLine, "x = x_fast + x_slow"});
    panels.push_back(std::move(coloured));
    panels.push_back(std::move(residual));
    write_png(directory / ("spot-" + file_stem(spot.spot) + ".png"), render_figure(panels));
  }
}

void write_motion_report(const std::filesystem::path& directory, const MotionFit& fit) {
  make_directory(directory);
  write_text(directory / "summary.txt", summary_text(fit.summary));

  std::ostringstream csv;
  csv << "# data and model of every pose (habanero calibrate motion); model = prediction from "
         "the window's start pose\n";
  csv << "time_s,robot,x_m,y_m,yaw_rad,model_x_m,model_y_m,model_yaw_rad,window_start,outlier\n";
  for (const auto& robot : fit.robots) {
    for (std::size_t i = 0; i < robot.time.size(); ++i) {
      csv << num(robot.time[i]) << "," << robot.robot;
      for (int k = 0; k < 3; ++k) csv << "," << num(robot.observed[i][k]);
      for (int k = 0; k < 3; ++k) csv << "," << num(robot.predicted[i][k]);
      csv << "," << (robot.window_start[i] ? 1 : 0) << "," << (robot.outlier[i] ? 1 : 0) << "\n";
    }
  }
  write_text(directory / "fit.csv", csv.str());
  if (!fit.per_robot.empty()) {
    // Each robot's own fit: the robot-to-robot spread (docs/calibration.md).
    std::ostringstream robots;
    robots << "# each robot fitted alone (habanero calibrate motion); used = in the fit file's "
              "robots spread\n";
    robots << "robot,used,speed_factor,speed_factor_se,separation_m,separation_se,"
              "time_constant_s,time_constant_se,lateral_slip_s,lateral_slip_se,reason\n";
    for (const auto& r : fit.per_robot) {
      robots << r.robot << "," << (r.used ? 1 : 0);
      for (const char* name : {"motor.speed_factor", "wheels.separation", "motor.time_constant",
                               "motor.lateral_slip"}) {
        const ParameterEstimate* p = r.summary.find(name);
        robots << "," << (p ? num(p->value) : "") << "," << (p ? num(p->standard_error) : "");
      }
      std::string reason = r.reason;
      for (char& c : reason) c = (c == ',' || c == '\n') ? ';' : c;
      robots << "," << reason << "\n";
    }
    write_text(directory / "robots.csv", robots.str());
  }

  constexpr double kDegree = 180.0 / std::numbers::pi;
  for (const auto& robot : fit.robots) {
    std::vector<double> x, y, yaw, mx, my, myaw, rpos, ryaw, outlier_pos, outlier_yaw;
    double unwrap = 0.0, previous = kNaN;
    for (std::size_t i = 0; i < robot.time.size(); ++i) {
      // Headings unwrapped for the plot, model shifted by the same turns.
      const double a = robot.observed[i][2];
      if (!std::isnan(previous)) {
        unwrap += std::remainder(a - previous, 2 * std::numbers::pi) - (a - previous);
      }
      previous = a;
      x.push_back(robot.observed[i][0]);
      y.push_back(robot.observed[i][1]);
      yaw.push_back((a + unwrap) * kDegree);
      mx.push_back(robot.predicted[i][0]);
      my.push_back(robot.predicted[i][1]);
      const double dyaw = std::remainder(robot.predicted[i][2] - a, 2 * std::numbers::pi);
      myaw.push_back((a + unwrap + dyaw) * kDegree);
      // Outliers are drawn at their distance from the model, signed like their x residual.
      const double dx = robot.observed[i][0] - robot.predicted[i][0];
      const double dy = robot.observed[i][1] - robot.predicted[i][1];
      const double dpos = 1000.0 * std::copysign(std::hypot(dx, dy), dx);
      rpos.push_back(robot.outlier[i] ? kNaN
                                      : 1000.0 * (robot.observed[i][0] - robot.predicted[i][0]));
      ryaw.push_back(robot.outlier[i] ? kNaN : -dyaw * kDegree);
      outlier_pos.push_back(robot.outlier[i] ? dpos : kNaN);
      outlier_yaw.push_back(robot.outlier[i] ? -dyaw * kDegree : kNaN);
    }
    std::vector<double> ry;
    for (std::size_t i = 0; i < robot.time.size(); ++i) {
      ry.push_back(robot.outlier[i] ? kNaN
                                    : 1000.0 * (robot.observed[i][1] - robot.predicted[i][1]));
    }
    const auto& t = robot.time;
    std::vector<PlotPanel> panels;
    const std::string title = "robot " + robot.robot + ": ";
    PlotPanel px{title + "x (model: predicted from each window's start)",
                 "time, s",
                 "m",
                 {},
                 {},
                 false,
                 false};
    px.series = {{t, x, kTracked, PlotSeries::Style::kDots, "tracked"},
                 {t, mx, kModel, PlotSeries::Style::kLine, "model"}};
    PlotPanel py{title + "y", "time, s", "m", {}, {}, false, false};
    py.series = {{t, y, kTracked, PlotSeries::Style::kDots, "tracked"},
                 {t, my, kModel, PlotSeries::Style::kLine, "model"}};
    PlotPanel pyaw{title + "heading (unwrapped)", "time, s", "deg", {}, {}, false, false};
    pyaw.series = {{t, yaw, kTracked, PlotSeries::Style::kDots, "tracked"},
                   {t, myaw, kModel, PlotSeries::Style::kLine, "model"}};
    PlotPanel pres{title + "position residuals (tracked - model); crosses: outliers",
                   "time, s",
                   "mm",
                   {},
                   {},
                   true,
                   false};
    pres.series = {{t, rpos, kChannelColour[0], PlotSeries::Style::kDots, "x"},
                   {t, ry, kChannelColour[1], PlotSeries::Style::kDots, "y"},
                   {t, outlier_pos, kOutlier, PlotSeries::Style::kCrosses, "", false}};
    PlotPanel phead{title + "heading residuals", "time, s", "deg", {}, {}, true, false};
    phead.series = {{t, ryaw, kChannelColour[2], PlotSeries::Style::kDots, "heading"},
                    {t, outlier_yaw, kOutlier, PlotSeries::Style::kCrosses, "", false}};
    panels = {px, py, pyaw, pres, phead};
    write_png(directory / ("robot-" + file_stem(robot.robot) + ".png"), render_figure(panels));

    PlotPanel path{title + "path", "x, m", "y, m", {}, {}, false, true};
    path.series = {{x, y, kTracked, PlotSeries::Style::kDots, "tracked"},
                   {mx, my, kModel, PlotSeries::Style::kLine, "model"}};
    write_png(directory / ("robot-" + file_stem(robot.robot) + "-path.png"),
              render_figure({path}, 900, 900));
  }
}

}  // namespace habanero::calibration
