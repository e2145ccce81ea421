// The shipped sample data are exactly what their documented generator makes, and they load.
#include <gtest/gtest.h>

#include "calibration/floor_data.h"
#include "calibration/motion_data.h"
#include "calibration/samples.h"
#include "test_support.h"

namespace habanero::calibration {
namespace {

TEST(SampleData, FloorFileIsWhatTheGeneratorMakes) {
  const std::string shipped =
      testing::read_file(HABANERO_MODELS_DIR "/data/sample-floor-spots.csv");
  // If this fails after a change to calibration/samples.cpp, regenerate with
  // habanero_make_samples and update models/data/README.md.
  EXPECT_TRUE(shipped == make_sample_floor_csv(kSampleFloorSeed))
      << "models/data/sample-floor-spots.csv differs from make_sample_floor_csv()";
  const auto data = load_floor_table(HABANERO_MODELS_DIR "/data/sample-floor-spots.csv", nullptr);
  EXPECT_EQ(data.spots.size(), 4u);
  EXPECT_EQ(data.observable, FloorObservable::kSrgb8);
}

TEST(SampleData, TrackingFileIsWhatTheGeneratorMakes) {
  const std::string shipped = testing::read_file(HABANERO_MODELS_DIR "/data/sample-tracking.csv");
  EXPECT_TRUE(shipped == make_sample_tracking_csv(kSampleTrackingSeed))
      << "models/data/sample-tracking.csv differs from make_sample_tracking_csv()";
  const auto data = load_tracking_table(HABANERO_MODELS_DIR "/data/sample-tracking.csv");
  EXPECT_EQ(data.robots.size(), 2u);
  EXPECT_EQ(data.pose_count(), 2u * 1801);
}

TEST(SampleData, GeneratorsDependOnTheirSeed) {
  EXPECT_NE(make_sample_floor_csv(1), make_sample_floor_csv(2));
  EXPECT_NE(make_sample_tracking_csv(1), make_sample_tracking_csv(2));
}

}  // namespace
}  // namespace habanero::calibration
