#pragma once
// Blob perception on an omnidirectional camera image: what the real robot runs on its image.
//
// 1. RGB → HSV (OpenCV 8-bit scale: hue 0–180, saturation and value 0–255).
// 2. Per colour, the HSV window of the camera model (cv::inRange; a red window wraps through 0).
//    Steps 1–2 are defined by colour_mask_opencv() (cv::cvtColor + cv::inRange). BlobDetector
//    computes the same masks in one fused pass with OpenCV's own integer HSV arithmetic, which
//    skips the hue of the (many) pixels too grey or too dark for every window: 11 µs of
//    cvtColor and 7 inRange passes become ~1.5 µs on a 72 × 26 image. A test checks that both
//    give identical masks for all 2^24 colours.
// 3. Connected components of each colour's mask (4 or 8 neighbours), joined across the polar
//    image's seam (the last bearing row touches the first). Labelled here on runs of pixels
//    (a run per row and colour, linked to the overlapping runs of the row before by union-find)
//    rather than by cv::connectedComponents on a mask: the same components (a test compares
//    them on random and rendered images), without the mask, the label image or a pass over it.
// 4. Each component's area and centroid are computed in the *real image's* pixel coordinates
//    — every polar pixel stands for the cell ρ Δρ Δφ of the mirror disc — so area limits and
//    centroids mean the same at any rendering resolution and for a resampled real image. The
//    centroid is the Cartesian moment centroid of the blob in the mirror image (what a blob
//    finder on the robot's image computes); a blob that surrounds the robot (a robot standing in
//    a large pheromone patch) therefore has its centroid near the centre and a distance below
//    the 4.5 cm the behaviours use, and an extended blob's centroid is not its middle on the
//    floor (trail pieces: 7 % mean distance error at any sampling, bench_camera).
// 5. Bearing = the centroid's image angle (robot frame, counter-clockwise, 0 ahead) and
//    distance = the floor fit at the centroid's radius, scaled for the colour's height:
//    d = α β^ρ (h − z)/h (CameraModel::distance_at_height; z = 0 for the pheromone, the LED
//    height for lit blocks).
//
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "optics/camera_mirror.h"
#include "optics/camera_model.h"

namespace habanero::optics {

struct Blob {
  BlobColour colour = BlobColour::kRed;
  /// Bearing of the centroid in the robot frame, radians in (−π, π], counter-clockwise,
  /// 0 straight ahead.
  double angle = 0.0;
  /// Horizontal distance from the camera axis, metres.
  double distance = 0.0;
  /// Area, pixels² of the real image.
  double area = 0.0;
  /// Radius of the centroid, real-image pixels.
  double pixel_radius = 0.0;
};

/// Perception with scratch buffers kept between frames (one per thread or robot).
class BlobDetector {
 public:
  /// Throws std::invalid_argument listing the model's problems.
  explicit BlobDetector(const CameraModel& model);

  /// Blobs of a polar image (CV_8UC3 RGB, bearings × radial_bins), by colour (BlobColour
  /// order) then by first pixel in row-major order. Throws std::invalid_argument on a wrong
  /// size or type.
  void detect(const cv::Mat& polar, std::vector<Blob>& blobs);
  /// Blobs of a real camera image (the model's mirror_image geometry, RGB): resampled into the
  /// polar layout, then detect().
  void detect_mirror_image(const cv::Mat& mirror, std::vector<Blob>& blobs);

  /// The fused pass's mask of colour `c` for any CV_8UC3 RGB image (255 inside the window, 0
  /// outside), equal to colour_mask_opencv(); for tests and inspection.
  void colour_mask(const cv::Mat& image, BlobColour c, cv::Mat& mask);

 private:
  // Bit c of classes_ is set where the pixel lies in window c.
  void classify(const cv::Mat& image);
  void extract_mask(int colour, cv::Mat& mask) const;
  static int find(std::vector<int>& parent, int label);
  // Components of colour c's pixels, blobs appended (see detect()).
  void label_colour(int colour, std::vector<Blob>& blobs);

  CameraModel model_;
  std::optional<MirrorImageMapper> mapper_;  // built on the first real image
  // Σ over columns < i of one cell's area (real-image pixels²) and of area · radius (pixels³).
  std::vector<double> column_area_prefix_;
  std::vector<double> column_moment_prefix_;
  std::vector<double> row_cos_;
  std::vector<double> row_sin_;
  // OpenCV's RGB → HSV hue table (hsv_shift = 12): h = h6·hdiv[diff], rounded.
  std::array<int, 256> hue_divisor_{};
  // Bit c of entry h: h lies in window c's hue range.
  std::array<std::uint8_t, 256> hue_windows_{};
  // Bit c of entry [v << 8 | (v − min)]: OpenCV's rounded saturation and the value v lie in
  // window c's ranges.
  std::vector<std::uint8_t> saturation_value_windows_;
  int any_saturation_min_ = 0;  // the lowest saturation_min and value_min of all windows
  int any_value_min_ = 0;
  // Scratch.
  cv::Mat polar_;
  cv::Mat classes_;           // CV_8U
  std::uint8_t present_ = 0;  // bit c: some pixel of the last classify() is in window c
  struct Run {  // pixels [begin, end) of one row, all in the colour's window
    int row;
    int begin;
    int end;
  };
  std::vector<int> candidates_;      // columns of one row's candidate pixels (classify)
  std::vector<std::uint16_t> value_diff_;  // per pixel: (v << 8) | (v − min channel) (classify)
  std::vector<std::uint8_t> planes_;        // the pixels' red, green and blue planes (classify)
  std::vector<std::uint64_t> image_bits_;  // the image's pixels of one colour, bit p = pixel p
  std::vector<std::uint64_t> row_mask_;    // one row of them, bit i = column i (rows over 64)
  std::vector<Run> runs_;            // raster order; label_colour uses its first n_runs
  std::vector<int> row_first_;       // index of each row's first run; rows + 1 entries
  std::vector<int> run_parent_;      // union-find over runs, the root the lowest index
  std::vector<int> component_;       // per run: its component before the seam is joined
  std::vector<int> parent_;          // union-find over components across the seam
  std::vector<double> sums_;         // per component: area, Σ area·x, Σ area·y
};

/// Steps 1–2 by the book: cv::cvtColor(RGB → HSV) then cv::inRange (two ranges OR'ed for a
/// window that wraps through hue 0). `image`: CV_8UC3 RGB of any size; `mask`: CV_8U, 255 inside.
void colour_mask_opencv(const cv::Mat& image, const ColourWindow& window, cv::Mat& mask);

/// Convenience for single images: BlobDetector(model).detect(polar).
std::vector<Blob> perceive(const cv::Mat& polar, const CameraModel& model);
/// Convenience for single real images: BlobDetector(model).detect_mirror_image(mirror).
std::vector<Blob> perceive_mirror_image(const cv::Mat& mirror, const CameraModel& model);

}  // namespace habanero::optics
