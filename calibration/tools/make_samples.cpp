// Writes the shipped sample data: models/data/sample-floor-spots.csv and
// models/data/sample-tracking.csv (see calibration/samples.h for how they are made).
//   habanero_make_samples [OUTPUT_DIR]    (default: the models/data folder of the source tree)
#include <exception>
#include <filesystem>
#include <iostream>

#include "calibration/samples.h"
#include "core/atomic_file.h"

int main(int argc, char** argv) {
  using namespace habanero;
  try {
    const std::filesystem::path dir = argc > 1
                                          ? std::filesystem::path(argv[1])
                                          : std::filesystem::path(HABANERO_MODELS_DIR) / "data";
    std::filesystem::create_directories(dir);
    const struct {
      const char* name;
      std::string text;
    } files[] = {
        {"sample-floor-spots.csv",
         calibration::make_sample_floor_csv(calibration::kSampleFloorSeed)},
        {"sample-tracking.csv",
         calibration::make_sample_tracking_csv(calibration::kSampleTrackingSeed)},
    };
    for (const auto& f : files) {
      core::AtomicFile out(dir / f.name);
      out.stream() << f.text;
      out.commit();
      std::cerr << "wrote " << (dir / f.name).string() << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
