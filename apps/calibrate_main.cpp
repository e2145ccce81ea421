// `habanero calibrate photochromic|motion ...`: a program of its own, which `habanero`
// executes, because Ceres and OpenCV's video and image codecs bring ~200 shared libraries whose
// dynamic linking would slow every start of `habanero` (irace starts one per evaluation).
#include <CLI/CLI.hpp>
#include <iostream>

#include "apps/exit_code.h"
#include "core/allocator.h"
#include "core/atomic_file.h"
#include "calibration/command.h"
#include "core/error.h"

int main(int argc, char** argv) {
  habanero::core::keep_freed_memory();  // core/allocator.h
  using habanero::calibration::CalibrateOptions;
  CLI::App app{"habanero calibrate: fit the floor or the e-puck's motion to recorded data"};
  app.name("habanero calibrate");
  CalibrateOptions o;
  std::string kind;
  app.add_option("kind", kind, "photochromic or motion")
      ->required()
      ->check(CLI::IsMember({"photochromic", "motion"}));
  app.add_option("--data", o.data,
                 "Spot time series or tracking log (CSV); with --video, the UV exposure log")
      ->required();
  app.add_option("--video", o.video, "Floor video (photochromic)");
  app.add_option("--regions", o.regions, "Regions of the video: spot,x,y,w,h in pixels");
  app.add_option("--out", o.out, "Model file to write (material or e-puck)")->required();
  app.add_option("--report", o.report_dir, "Folder for plots and the summary");
  app.add_option("--models", o.models_dir, "Folder of the default model files");
  app.add_option("--material", o.prior_material, "Prior material (starting values)");
  app.add_option("--robot", o.robot_model, "Robot model the fitted one is based on");
  app.add_option("--uv-module", o.uv_module, "UV module file (pwm + distance data)");
  app.add_option("--led", o.led_id, "LED id for pwm + distance data")->capture_default_str();
  app.add_option("--name", o.material_name, "Name of the written material");
  app.add_flag("--force", o.force,
               "Replace an existing --out file and an existing --report folder (as a whole)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "habanero calibrate: " << e.what() << "\nRun with --help for more information.\n";
    return 2;
  }
  o.kind = kind == "motion" ? CalibrateOptions::Kind::kMotion : CalibrateOptions::Kind::kPhotochromic;
  // A fit does not poll for Ctrl-C: a signal removes the temporaries and ends the program.
  habanero::core::remove_temporaries_on_fatal_signals(/*termination=*/true);
  return habanero::app::exit_code(
      "habanero calibrate", [&] { return habanero::calibration::run_calibrate(o); },
      [](const std::string& what) -> std::string {
        // Problems of a data table (file.csv:LINE: ...) are not problems of a model file.
        const std::string first = what.substr(0, what.find(':'));
        const bool model = first.size() >= 4 && first.compare(first.size() - 4, 4, ".xml") == 0;
        return model ? "invalid model" : "invalid data";
      });
}
