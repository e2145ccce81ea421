#include "calibration/command.h"

#include <iostream>
#include <optional>

#include "calibration/motion_data.h"
#include "calibration/report.h"
#include "core/error.h"
#include "core/model.h"
#include "photochromic/material.h"
#include "robots/epuck/epuck_model.h"

namespace habanero::calibration {

namespace {

std::filesystem::path or_default(const std::filesystem::path& given,
                                 const std::filesystem::path& models_dir, const char* relative) {
  return given.empty() ? models_dir / relative : given;
}

void require_file(const std::filesystem::path& path, const char* what) {
  if (!std::filesystem::is_regular_file(path)) {
    throw core::UsageError(std::string(what) + " '" + path.string() + "': no such file");
  }
}

void warn(const FitSummary& summary) {
  if (summary.ill_conditioned) {
    std::cerr << "warning: " << summary.title << " is ill-conditioned: " << summary.conditioning
              << "\n";
  }
  if (!summary.converged) {
    std::cerr << "warning: " << summary.title << " did not converge (" << summary.termination
              << ")\n";
  }
}

int run_photochromic(const CalibrateOptions& o) {
  const auto prior_file = or_default(o.prior_material, o.models_dir, "floor/phormica.xml");
  require_file(prior_file, "prior material");
  auto prior = photochromic::load_photochromic_material(core::ModelDocument::load_file(prior_file));
  prior.name = o.material_name.empty() ? o.out.stem().string() : o.material_name;

  // The LED model is needed only for pwm + distance columns.
  const CsvTable table = read_csv(o.data);
  std::optional<PointSourceLed> led;
  if (table_needs_led(table)) {
    const auto uv = or_default(o.uv_module, o.models_dir, "optics/uv-ring.xml");
    require_file(uv, "UV module file");
    led = load_point_source_led(uv, o.led_id);
  }
  const PointSourceLed* led_ptr = led ? &*led : nullptr;
  const FloorData data =
      o.video.empty() ? parse_floor_table(table, led_ptr)
                      : load_floor_video(o.video, o.regions, o.data, o.video_options, led_ptr);

  const PhotochromicFit fit = fit_photochromic(data, prior, o.photochromic);
  write_material(o.out, fit, data, prior_file.string());
  if (!o.report_dir.empty()) write_photochromic_report(o.report_dir, fit);
  std::cout << fit.summary.brief_report() << "\n";
  warn(fit.summary);
  return 0;
}

int run_motion(const CalibrateOptions& o) {
  const auto robot_file = or_default(o.robot_model, o.models_dir, "epuck.xml");
  require_file(robot_file, "robot model");
  const auto robot = epuck::load_epuck_model(core::ModelDocument::load_file(robot_file));
  const TrackingData data = load_tracking_table(o.data);
  const MotionFit fit = fit_motion(data, robot.wheel_radius, robot.wheel_separation, o.motion);
  write_robot_model(o.out, fit, robot_file, data);
  if (!o.report_dir.empty()) write_motion_report(o.report_dir, fit);
  std::cout << fit.summary.brief_report() << "\n";
  warn(fit.summary);
  return 0;
}

}  // namespace

std::vector<std::string> CalibrateOptions::validate() const {
  std::vector<std::string> problems;
  const bool photochromic_kind = kind == Kind::kPhotochromic;
  if (data.empty()) problems.push_back("data = '': a data file is required (--data)");
  if (out.empty()) problems.push_back("out = '': an output model file is required (--out)");
  if (!out.empty()) {
    const auto parent = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(parent)) {
      problems.push_back("out = '" + out.string() + "': folder '" + parent.string() +
                         "' does not exist");
    }
    if (std::filesystem::is_directory(out)) {
      problems.push_back("out = '" + out.string() + "': is a folder, not a file");
    }
  }
  if (!report_dir.empty() && std::filesystem::exists(report_dir) &&
      !std::filesystem::is_directory(report_dir)) {
    problems.push_back("report_dir = '" + report_dir.string() + "': exists and is not a folder");
  }
  if (!video.empty() && !photochromic_kind) {
    problems.push_back("video = '" + video.string() +
                       "': only photochromic calibration reads "
                       "videos");
  }
  if (video.empty() != regions.empty()) {
    problems.push_back(video.empty() ? "regions = '" + regions.string() + "': needs --video"
                                     : "video = '" + video.string() + "': needs --regions");
  }
  if (video_options.fps < 0) {
    problems.push_back("video_options.fps = " + format_number(video_options.fps) +
                       ": must be > 0 (or 0: from the video)");
  }
  for (const auto& [path, what] :
       {std::pair{data, "data"}, std::pair{video, "video"}, std::pair{regions, "regions"}}) {
    if (!path.empty() && !std::filesystem::is_regular_file(path)) {
      problems.push_back(std::string(what) + " = '" + path.string() + "': no such file");
    }
  }
  const auto fit = photochromic_kind ? photochromic.validate() : motion.validate();
  problems.insert(problems.end(), fit.begin(), fit.end());
  return problems;
}

int run_calibrate(const CalibrateOptions& options) {
  if (const auto problems = options.validate(); !problems.empty()) {
    std::string message = "calibrate:";
    for (const auto& p : problems) message += "\n  " + p;
    throw core::UsageError(message);
  }
  return options.kind == CalibrateOptions::Kind::kPhotochromic ? run_photochromic(options)
                                                               : run_motion(options);
}

}  // namespace habanero::calibration
