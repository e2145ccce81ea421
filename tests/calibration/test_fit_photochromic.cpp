// The photochromic fit: recovering known materials (with noise, outliers, other observables,
// fatigue), reporting ill-conditioned data as such, the material file it writes, and the sample
// file's fit reproduced by the simulator's own field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include <filesystem>

#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "calibration/fit_photochromic.h"
#include "calibration/floor_data.h"
#include "core/error.h"
#include "core/model.h"
#include "core/random.h"
#include "photochromic/field.h"
#include "synthetic.h"
#include "test_support.h"

namespace habanero::calibration {
namespace {

using testing::default_floor_options;
using ::testing::HasSubstr;
using testing::synthetic_floor;
using testing::truth_of;

// Every fitted parameter within `k` standard errors of the truth (k = 4: a failure by chance
// has probability ~1e-4 per parameter).
void expect_within_errors(const PhotochromicFit& fit, const photochromic::PhotochromicMaterial& m,
                          double k) {
  const auto truth = truth_of(m);
  for (const auto& p : fit.summary.parameters) {
    if (!p.fitted) continue;
    ASSERT_TRUE(std::isfinite(p.standard_error)) << p.name;
    EXPECT_LE(std::abs(p.value - truth.at(p.name)), k * p.standard_error)
        << p.name << ": " << p.value << " vs truth " << truth.at(p.name) << " (SE "
        << p.standard_error << ")";
    EXPECT_LT(p.lower, p.value) << p.name;
    EXPECT_GT(p.upper, p.value) << p.name;
  }
}

TEST(PhotochromicFit, RecoversAKnownMaterial) {
  core::RandomStream rng(1, "photochromic-fit/known");
  const auto truth = testing::random_material(rng);
  const auto data = synthetic_floor(truth, default_floor_options(), rng);
  const auto fit = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
  EXPECT_TRUE(fit.summary.converged) << fit.summary.full_report();
  EXPECT_FALSE(fit.summary.ill_conditioned) << fit.summary.conditioning;
  expect_within_errors(fit, truth, 4.0);
  // Residuals at the noise level (1.5 counts), no outliers invented.
  for (const auto& g : fit.summary.residuals) {
    EXPECT_NEAR(g.rms_all, 1.5, 0.1) << g.name;
    EXPECT_LE(g.outliers, 2u) << g.name;
  }
  // Values not fitted come from the prior.
  const auto* fatigue = fit.summary.find("fatigue.per_conversion");
  ASSERT_NE(fatigue, nullptr);
  EXPECT_FALSE(fatigue->fitted);
  EXPECT_EQ(fit.material.detection_green_drop, testing::shipped_prior().detection_green_drop);
}

TEST(PhotochromicFit, RobustToFivePercentOutliers) {
  for (int trial = 0; trial < 3; ++trial) {
    core::RandomStream rng(10 + trial, "photochromic-fit/outliers");
    const auto truth = testing::random_material(rng);
    auto options = default_floor_options();
    options.outlier_fraction = 0.05;
    const auto data = synthetic_floor(truth, options, rng);
    const auto fit = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
    expect_within_errors(fit, truth, 4.0);
    // Gross errors (20-60 sigma) are all found, and few good values are taken for outliers.
    const double injected = 0.05 * static_cast<double>(data.observation_count());
    EXPECT_NEAR(static_cast<double>(fit.summary.outlier_count), injected, 0.2 * injected);
  }
}

TEST(PhotochromicFit, FitsEveryObservable) {
  for (auto observable :
       {FloorObservable::kSrgb8, FloorObservable::kReflectance, FloorObservable::kDensity}) {
    core::RandomStream rng(20, "photochromic-fit/observables");
    const auto truth = testing::random_material(rng);
    auto options = default_floor_options();
    options.observable = observable;
    options.noise_sigma = observable == FloorObservable::kSrgb8 ? 1.5 : 0.005;
    const auto data = synthetic_floor(truth, options, rng);
    const auto fit = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
    SCOPED_TRACE(std::string(observable_unit(observable)));
    expect_within_errors(fit, truth, 4.0);
    // Density data are relative to the white floor, which they cannot determine.
    EXPECT_EQ(fit.summary.find("appearance.white.g")->fitted,
              observable != FloorObservable::kDensity);
  }
}

TEST(PhotochromicFit, ChannelsAbsentFromTheDataKeepThePrior) {
  core::RandomStream rng(21, "photochromic-fit/green-only");
  const auto truth = testing::random_material(rng);
  auto data = synthetic_floor(truth, default_floor_options(), rng);
  data.channels = {false, true, false};
  for (auto& spot : data.spots) {
    for (auto& s : spot.samples) s.observed = {false, true, false};
  }
  const auto prior = testing::shipped_prior();
  const auto fit = fit_photochromic(data, prior, PhotochromicFitOptions());
  expect_within_errors(fit, truth, 4.0);
  EXPECT_FALSE(fit.summary.find("appearance.density.r")->fitted);
  EXPECT_EQ(fit.material.coloured_density[0], prior.coloured_density[0]);
  EXPECT_EQ(fit.material.white_reflectance[2], prior.white_reflectance[2]);
}

TEST(PhotochromicFit, RecoversFatigueWhenAsked) {
  core::RandomStream rng(30, "photochromic-fit/fatigue");
  auto truth = testing::random_material(rng);
  truth.fatigue_per_conversion = 0.02;
  auto options = default_floor_options();
  // Many full colouring cycles: each converts most of the pigment once.
  options.spots.push_back({});
  for (double t = 5; t < 290; t += 15) options.spots.back().push_back({t, 2.0, 50.0});
  const auto data = synthetic_floor(truth, options, rng);
  PhotochromicFitOptions fit_options;
  fit_options.fit_fatigue = true;
  const auto fit = fit_photochromic(data, testing::shipped_prior(), fit_options);
  expect_within_errors(fit, truth, 4.0);
  const auto* fatigue = fit.summary.find("fatigue.per_conversion");
  ASSERT_TRUE(fatigue->fitted);
  EXPECT_NEAR(fatigue->value, 0.02, 0.004);
  // Without fatigue in the model the same data fit clearly worse.
  const auto without = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
  EXPECT_GT(without.summary.residuals[1].rms_all, 1.2 * fit.summary.residuals[1].rms_all);
}

TEST(PhotochromicFit, DataWithoutUvAreIllConditioned) {
  core::RandomStream rng(40, "photochromic-fit/dark");
  const auto truth = testing::random_material(rng);
  auto options = default_floor_options();
  for (auto& pulses : options.spots) pulses.clear();
  const auto data = synthetic_floor(truth, options, rng);
  const auto fit = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
  EXPECT_TRUE(fit.summary.ill_conditioned);
  EXPECT_FALSE(fit.summary.covariance_available);
  EXPECT_THAT(fit.summary.conditioning, HasSubstr("ILL-CONDITIONED: no data constrains"));
  EXPECT_THAT(fit.summary.brief_report(), HasSubstr("ILL-CONDITIONED"));
  // The white floor alone is still measured.
  EXPECT_NEAR(fit.material.white_reflectance[1], truth.white_reflectance[1], 0.003);
}

TEST(PhotochromicFit, SingleWeakExposureConfoundsColouringAndDensity) {
  // Far from saturation x ≈ k E t and the colour ≈ density · x: only their product shows.
  core::RandomStream rng(41, "photochromic-fit/weak");
  auto truth = testing::random_material(rng);
  truth.colouring_per_irradiance = 0.1;
  auto options = default_floor_options();
  options.spots = {{{10.0, 2.0, 0.02}}};
  options.noise_sigma = 0.5;
  const auto data = synthetic_floor(truth, options, rng);
  const auto fit = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
  EXPECT_TRUE(fit.summary.ill_conditioned) << fit.summary.full_report();
  EXPECT_THAT(fit.summary.conditioning, HasSubstr("colouring.per_irradiance"));
  EXPECT_THAT(fit.summary.conditioning, HasSubstr("appearance.density.g"));
}

TEST(PhotochromicFit, IsDeterministic) {
  core::RandomStream rng(50, "photochromic-fit/determinism");
  const auto truth = testing::random_material(rng);
  const auto data = synthetic_floor(truth, default_floor_options(), rng);
  const auto a = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
  const auto b = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
  for (std::size_t i = 0; i < a.summary.parameters.size(); ++i) {
    const auto& pa = a.summary.parameters[i];
    const auto& pb = b.summary.parameters[i];
    EXPECT_EQ(pa.value, pb.value) << pa.name;
    if (pa.fitted) {
      EXPECT_EQ(pa.standard_error, pb.standard_error) << pa.name;
    }
  }
  EXPECT_EQ(a.summary.final_cost, b.summary.final_cost);
}

TEST(PhotochromicFit, CanBeInterrupted) {
  core::RandomStream rng(51, "photochromic-fit/interrupt");
  const auto truth = testing::random_material(rng);
  const auto data = synthetic_floor(truth, default_floor_options(), rng);
  PhotochromicFitOptions options;
  int polls = 0;
  options.fit.interrupted = [&] { return ++polls > 5; };  // a Ctrl-C a few iterations in
  EXPECT_THROW(fit_photochromic(data, testing::shipped_prior(), options), core::Interrupted);
  EXPECT_GT(polls, 5);
}

TEST(PhotochromicFit, BadOptionsAreRefused) {
  PhotochromicFitOptions options;
  options.fit.confidence = 1.5;
  options.start_factors = {-1.0};
  const FloorData data;
  try {
    fit_photochromic(data, testing::shipped_prior(), options);
    FAIL() << "no exception";
  } catch (const core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("confidence = 1.5: must be in (0, 1)"));
    EXPECT_THAT(e.what(), HasSubstr("start_factors: -1: must be > 0"));
  }
}

// Simulates a spot of `data` in a PhotochromicField of `material` and returns the predicted
// observation of every sample (the simulator's path, independent of the fit's code).
std::vector<std::array<double, 3>> simulate_spot(const photochromic::PhotochromicMaterial& m,
                                                 const FloorSpot& spot,
                                                 FloorObservable observable) {
  photochromic::PhotochromicField field(m, 0.0, 0.01, 0.0, 0.01, 0.01);
  const photochromic::CellIndex cell{0, 0};
  std::vector<std::array<double, 3>> out;
  // Exposure edges: the schedule's steps; reads at the samples, in time order.
  double t = spot.start_time();
  std::size_t next = 0;
  auto expose_until = [&](double until) {
    while (t < until) {
      while (next < spot.schedule.size() && spot.schedule[next].start <= t) ++next;
      const double edge =
          next < spot.schedule.size() ? std::min(until, spot.schedule[next].start) : until;
      field.expose(cell, spot.irradiance_at(t), t, edge);
      t = edge;
    }
  };
  for (const auto& s : spot.samples) {
    expose_until(s.time);
    const double x = field.coloured_fraction(cell, s.time);
    const Eigen::Vector3d r = photochromic::reflectance(m, x);
    std::array<double, 3> v{};
    for (int c = 0; c < 3; ++c) {
      v[c] =
          observable == FloorObservable::kSrgb8
              ? 255.0 * (r[c] <= 0.0031308 ? 12.92 * r[c] : 1.055 * std::pow(r[c], 1 / 2.4) - 0.055)
              : (observable == FloorObservable::kLinear8 ? 255.0 * r[c] : r[c]);
    }
    out.push_back(v);
  }
  return out;
}

TEST(PhotochromicFit, SampleFileFitIsReproducedByTheSimulator) {
  const auto data = load_floor_table(HABANERO_MODELS_DIR "/data/sample-floor-spots.csv", nullptr);
  const auto fit = fit_photochromic(data, testing::shipped_prior(), PhotochromicFitOptions());
  EXPECT_TRUE(fit.summary.converged);
  EXPECT_FALSE(fit.summary.ill_conditioned);
  testing::TempDir dir("sample-fit");
  write_material(dir / "phormica-fitted.xml", fit, data, "phormica.xml");
  const auto material = photochromic::load_photochromic_material(
      core::ModelDocument::load_file(dir / "phormica-fitted.xml"));

  // The loaded material, simulated by the field, replays the file's fade curves as closely
  // as the fit said it does: the same RMS over every value and over the inliers.
  for (int c = 0; c < 3; ++c) {
    double all = 0, inliers = 0, max_gap = 0;
    std::size_t n = 0, n_in = 0;
    for (std::size_t s = 0; s < data.spots.size(); ++s) {
      const auto simulated = simulate_spot(material, data.spots[s], data.observable);
      for (std::size_t i = 0; i < simulated.size(); ++i) {
        const auto& sample = data.spots[s].samples[i];
        if (!sample.observed[c]) continue;
        const double e = sample.value[c] - simulated[i][c];
        all += e * e;
        ++n;
        max_gap = std::max(max_gap, std::abs(simulated[i][c] - fit.spots[s].predicted[i][c]));
        if (!fit.spots[s].outlier[i][c]) {
          inliers += e * e;
          ++n_in;
        }
      }
    }
    const auto& reported = fit.summary.residuals[c];
    EXPECT_LE(std::sqrt(all / static_cast<double>(n)), reported.rms_all * (1 + 1e-6))
        << reported.name;
    EXPECT_LE(std::sqrt(inliers / static_cast<double>(n_in)), reported.rms_inliers * (1 + 1e-6))
        << reported.name;
    EXPECT_LT(max_gap, 1e-6) << "field and fit disagree, channel " << reported.name;
    // The inliers scatter at the camera noise of the generator (about 2 counts).
    EXPECT_LT(reported.rms_inliers, 3.0) << reported.name;
  }
  // The generator's 3-population kinetics (models/data/README.md) is approximated, not hit:
  // the colouring rate, shared by all populations, comes out close.
  EXPECT_NEAR(material.colouring_per_irradiance, 0.45, 0.03);
  EXPECT_NEAR(material.coloured_density[1], 0.52, 0.03);
}

TEST(PhotochromicFit, MaterialFileCarriesProvenance) {
  core::RandomStream rng(60, "photochromic-fit/xml");
  const auto truth = testing::random_material(rng);
  auto data = synthetic_floor(truth, default_floor_options(), rng);
  data.sources = {"synthetic.csv (FNV-1a 0x0123456789abcdef)"};
  auto prior = testing::shipped_prior();
  prior.name = "calibrated";
  const auto fit = fit_photochromic(data, prior, PhotochromicFitOptions());
  const std::string xml = material_xml(fit, data, "models/floor/phormica.xml");
  EXPECT_THAT(xml, HasSubstr("provenance: habanero calibrate photochromic"));
  EXPECT_THAT(xml, HasSubstr("FNV-1a 0x0123456789abcdef"));
  EXPECT_THAT(xml, HasSubstr("residuals (data units)"));
  EXPECT_THAT(xml, HasSubstr("colouring.per_irradiance = "));
  EXPECT_THAT(xml, HasSubstr("+/-"));
  EXPECT_THAT(xml, HasSubstr("<material name=\"calibrated\">"));
  EXPECT_EQ(xml.find("--", xml.find("<!--") + 4), xml.find("-->", xml.find("<!--")));
  const auto loaded =
      photochromic::load_photochromic_material(core::ModelDocument::parse(xml, "fitted.xml"));
  EXPECT_NEAR(loaded.fast_fading_rate, fit.material.fast_fading_rate,
              1e-9 * fit.material.fast_fading_rate);
  EXPECT_EQ(loaded.detection_green_drop, prior.detection_green_drop);
  EXPECT_EQ(loaded.reference_temperature, prior.reference_temperature);
  // A prior file that can be read is named with the hash of its bytes, as the data is.
  const auto prior_path = std::filesystem::temp_directory_path() / "habanero-prior-hash.xml";
  { std::ofstream(prior_path) << "abc"; }  // FNV-1a 64 of "abc": 0xe71fa2190541574b
  const std::string hashed = material_xml(fit, data, prior_path.string());
  EXPECT_THAT(hashed, HasSubstr("prior: " + prior_path.string() + " (FNV-1a 0xe71fa2190541574b)"));
  std::filesystem::remove(prior_path);
}

TEST(PhotochromicFit, VideoRoundTrip) {
  core::RandomStream rng(70, "photochromic-fit/video");
  const auto truth = testing::random_material(rng);
  auto options = default_floor_options();
  options.observable = FloorObservable::kSrgb8;
  options.noise_sigma = 1.0;
  const auto data = synthetic_floor(truth, options, rng);

  // A 2 fps video of the spots as flat patches on a grey floor (MJPEG: lossy, as real videos).
  testing::TempDir dir("video");
  const int patch = 16;
  const cv::Size size(patch * 2 * static_cast<int>(data.spots.size()), 2 * patch);
  cv::VideoWriter writer((dir / "floor.avi").string(), cv::CAP_OPENCV_MJPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 2.0, size);
  ASSERT_TRUE(writer.isOpened());
  std::ostringstream regions, log;
  regions << "spot,x,y,w,h\n";
  log << "time_s,spot,irradiance_W_m2\n";
  for (std::size_t s = 0; s < data.spots.size(); ++s) {
    const int x = static_cast<int>(s) * 2 * patch + patch / 2;
    // The region excludes the patch's edge, where compression blurs into the floor.
    regions << data.spots[s].name << "," << x + 2 << "," << patch / 2 + 2 << "," << patch - 4 << ","
            << patch - 4 << "\n";
    for (const auto& step : data.spots[s].schedule) {
      log << step.start << "," << data.spots[s].name << "," << step.irradiance << "\n";
    }
  }
  for (std::size_t i = 0; i < data.spots[0].samples.size(); ++i) {
    cv::Mat frame(size, CV_8UC3, cv::Scalar(128, 128, 128));
    for (std::size_t s = 0; s < data.spots.size(); ++s) {
      const auto& v = data.spots[s].samples[i].value;
      const int x = static_cast<int>(s) * 2 * patch + patch / 2;
      frame(cv::Rect(x, patch / 2, patch, patch))
          .setTo(cv::Scalar(std::round(v[2]), std::round(v[1]), std::round(v[0])));
    }
    writer.write(frame);
  }
  writer.release();
  testing::write_file(dir / "regions.csv", regions.str());
  testing::write_file(dir / "log.csv", log.str());

  const auto video =
      load_floor_video(dir / "floor.avi", dir / "regions.csv", dir / "log.csv", {}, nullptr);
  ASSERT_EQ(video.spots.size(), data.spots.size());
  ASSERT_EQ(video.spots[0].samples.size(), data.spots[0].samples.size());
  EXPECT_DOUBLE_EQ(video.spots[0].samples[3].time, 1.5);  // from the file's 2 fps
  const auto fit = fit_photochromic(video, testing::shipped_prior(), PhotochromicFitOptions());
  EXPECT_FALSE(fit.summary.ill_conditioned);
  const auto t = truth_of(truth);
  for (const auto& p : fit.summary.parameters) {
    if (!p.fitted) continue;
    // Compression shifts colours by a count or so: a relative tolerance, not the intervals.
    EXPECT_NEAR(p.value, t.at(p.name), 0.05 * t.at(p.name)) << p.name;
  }
}

TEST(PhotochromicFit, VideoRegionsMustFitTheFrame) {
  testing::TempDir dir("video-regions");
  cv::VideoWriter writer((dir / "floor.avi").string(), cv::CAP_OPENCV_MJPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5.0, cv::Size(32, 32));
  ASSERT_TRUE(writer.isOpened());
  for (int i = 0; i < 3; ++i) writer.write(cv::Mat(32, 32, CV_8UC3, cv::Scalar(200, 200, 200)));
  writer.release();
  testing::write_file(dir / "regions.csv", "spot,x,y,w,h\na,0,0,8,8\nb,30,0,8,8\n");
  testing::write_file(dir / "log.csv", "time_s,spot,irradiance_W_m2\n0,a,1\n");
  try {
    load_floor_video(dir / "floor.avi", dir / "regions.csv", dir / "log.csv", {}, nullptr);
    FAIL() << "no exception";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("regions.csv:3: region of spot 'b' extends outside the 32 x "
                                    "32 frame"));
  }
}

}  // namespace
}  // namespace habanero::calibration
