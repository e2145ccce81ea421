#include "calibration/fit_file.h"
#include "calibration/command.h"

#include <unistd.h>

#include <iostream>
#include <memory>
#include <optional>

#include "calibration/motion_data.h"
#include "calibration/report.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/model.h"
#include "photochromic/material.h"
#include "robots/epuck/epuck_model.h"

namespace habanero::calibration {

namespace {

// The report is written into a fresh sibling folder and swapped in for the requested one only
// when the model file is written too: a failure leaves neither, and an old report (--force)
// is replaced as a whole.
class StagedFolder {
 public:
  explicit StagedFolder(std::filesystem::path final_path) : final_(std::move(final_path)) {
    if (final_.empty()) return;
    tmp_ = final_;
    tmp_ += ".tmp-" + std::to_string(::getpid());
    std::error_code ec;
    std::filesystem::remove_all(tmp_, ec);
    live_ = std::make_unique<core::LiveFolder>(tmp_);
  }
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  ~StagedFolder() {
    if (!tmp_.empty() && !done_) {
      std::error_code ec;
      std::filesystem::remove_all(tmp_, ec);
    }
  }
  const std::filesystem::path& path() const { return tmp_; }
  void commit() {
    if (tmp_.empty()) return;
    std::error_code ec;
    if (std::filesystem::exists(final_, ec)) {
      auto old = final_;
      old += ".old-" + std::to_string(::getpid());
      std::filesystem::rename(final_, old, ec);
      if (ec) throw core::UsageError("--report '" + final_.string() + "': " + ec.message());
      std::filesystem::rename(tmp_, final_, ec);
      if (ec) {
        std::filesystem::rename(old, final_, ec);
        throw core::UsageError("--report '" + final_.string() + "': cannot replace the folder");
      }
      std::filesystem::remove_all(old, ec);
    } else {
      std::filesystem::rename(tmp_, final_, ec);
      if (ec) throw core::UsageError("--report '" + final_.string() + "': " + ec.message());
    }
    done_ = true;
  }

 private:
  std::filesystem::path final_, tmp_;
  std::unique_ptr<core::LiveFolder> live_;
  bool done_ = false;
};

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (a.empty() || b.empty()) return false;
  if (std::filesystem::equivalent(a, b, ec) && !ec) return true;
  return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
}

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

// A long fit says how it is going (every 5 s once a solve has run 5 s), on stderr.
void report_progress(const std::string& line) { std::cerr << "calibrate: " << line << "\n"; }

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

  PhotochromicFitOptions fit_options = o.photochromic;
  if (!fit_options.fit.progress) fit_options.fit.progress = report_progress;
  std::cerr << "calibrate: fitting " << data.observation_count() << " observations of "
            << data.spots.size() << " spots\n";
  const PhotochromicFit fit = fit_photochromic(data, prior, fit_options);
  StagedFolder report(o.report_dir);
  if (!o.report_dir.empty()) write_photochromic_report(report.path(), fit);
  write_material(o.out, fit, data, prior_file.string());
  write_fit_file(fit_file_of(o.out), fit.summary, "photochromic", "material", o.out);
  report.commit();
  std::cout << fit.summary.brief_report() << "\n";
  warn(fit.summary);
  return 0;
}

int run_motion(const CalibrateOptions& o) {
  const auto robot_file = or_default(o.robot_model, o.models_dir, "epuck.xml");
  require_file(robot_file, "robot model");
  const auto robot = epuck::load_epuck_model(core::ModelDocument::load_file(robot_file));
  const TrackingData data = load_tracking_table(o.data);
  MotionFitOptions fit_options = o.motion;
  if (!fit_options.fit.progress) fit_options.fit.progress = report_progress;
  const MotionFit fit = fit_motion(data, robot.wheel_radius, robot.wheel_separation, fit_options);
  StagedFolder report(o.report_dir);
  if (!o.report_dir.empty()) write_motion_report(report.path(), fit);
  write_robot_model(o.out, fit, robot_file, data);
  write_fit_file(fit_file_of(o.out), fit.summary, "motion", "epuck", o.out, fit_members(fit));
  report.commit();
  std::cout << fit.summary.brief_report() << "\n";
  for (const auto& r : fit.per_robot) {
    std::cout << "  robot " << r.robot << ": ";
    if (r.summary.parameters.empty()) {
      std::cout << "not fitted: " << r.reason << "\n";
      continue;
    }
    std::cout << "speed_factor " << report_number(r.parameters.speed_factor, 5) << ", separation "
              << report_number(r.parameters.wheel_separation, 5) << " m, time_constant "
              << report_number(r.parameters.motor_time_constant, 3) << " s, lateral_slip "
              << report_number(r.parameters.lateral_slip, 3) << " s"
              << (r.used ? "" : " (not in the spread: " + r.reason + ")") << "\n";
  }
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
    } else if (std::filesystem::is_directory(out)) {
      problems.push_back("out = '" + out.string() + "': is a folder, not a file");
    } else if (const auto problem = core::output_file_problem(out); !problem.empty()) {
      problems.push_back("out = '" + out.string() + "': " + problem);
    } else if (std::filesystem::is_regular_file(core::output_target(out)) && !force) {
      problems.push_back("out = '" + out.string() +
                         "': exists; add --force to replace it");
    }
    // The fit file written beside it (calibration/fit_file.h) follows the same rules.
    const auto fit = fit_file_of(out);
    if (std::filesystem::is_directory(fit)) {
      problems.push_back("out = '" + out.string() + "': its fit file '" + fit.string() +
                         "' is a folder");
    } else if (std::filesystem::is_regular_file(core::output_target(fit)) && !force &&
               !std::filesystem::is_regular_file(core::output_target(out))) {
      problems.push_back("out = '" + out.string() + "': its fit file '" + fit.string() +
                         "' exists; add --force to replace it");
    }
    for (const auto& [input, what] :
         {std::pair{data, "--data"}, std::pair{video, "--video"}, std::pair{regions, "--regions"},
          std::pair{prior_material, "--material"}, std::pair{robot_model, "--robot"},
          std::pair{uv_module, "--uv-module"}}) {
      for (const auto& written : {out, fit}) {
        if (same_file(written, input)) {
          problems.push_back("out = '" + out.string() + "': " +
                             (written == out ? std::string("is") : "its fit file '" + fit.string() + "' is") +
                             " the input file of " + what +
                             " (the output must not overwrite an input)");
        }
      }
    }
  }
  if (!report_dir.empty()) {
    std::error_code ec;
    if (std::filesystem::exists(report_dir) && !std::filesystem::is_directory(report_dir)) {
      problems.push_back("report_dir = '" + report_dir.string() + "': exists and is not a folder");
    } else if (std::filesystem::is_directory(report_dir) &&
               !std::filesystem::is_empty(report_dir, ec) && !force) {
      problems.push_back("report_dir = '" + report_dir.string() +
                         "': exists and is not empty; add --force to replace it");
    } else {
      // The report is staged in a sibling folder: its parent must take a new folder.
      auto parent = std::filesystem::absolute(report_dir, ec).parent_path();
      auto probe = parent / (".habanero-probe-" + std::to_string(::getpid()));
      if (!std::filesystem::is_directory(parent, ec)) {
        problems.push_back("report_dir = '" + report_dir.string() + "': folder '" +
                           parent.string() + "' does not exist");
      } else if (!std::filesystem::create_directory(probe, ec) || ec) {
        problems.push_back("report_dir = '" + report_dir.string() +
                           "': cannot create a folder in '" + parent.string() + "'" +
                           (ec ? ": " + ec.message() : ""));
      } else {
        std::filesystem::remove(probe, ec);
      }
    }
    for (const auto& input : {data, video, regions, out}) {
      if (same_file(report_dir, input)) {
        problems.push_back("report_dir = '" + report_dir.string() + "': is an input or output file");
      }
    }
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
    problems.push_back("video_options.fps = " + report_number(video_options.fps) +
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
