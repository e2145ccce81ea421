#pragma once
// Conversion between the real camera's mirror image (352 × 288 RGB, mirror disc of radius
// 140 px, CameraModel::mirror_image) and the polar layout the renderer and perception use.
//
// to_polar() is how a recorded real image enters the same perception code as a rendered one:
// each polar pixel becomes the mean of the real image over its (bearing, radius) cell, sampled
// 4 × 4 times with bilinear interpolation (the cells at the outer radius span ~10 real pixels
// across, so point sampling would alias). to_mirror() draws a polar image as the robot would
// show it (nearest cell; black outside the rendered annulus), for viewing and videos.
#include <opencv2/core.hpp>

#include "optics/camera_model.h"

namespace habanero::optics {

class MirrorImageMapper {
 public:
  /// Throws std::invalid_argument listing the model's problems.
  explicit MirrorImageMapper(const CameraModel& model);

  /// `mirror`: CV_8UC3 of the model's mirror_image size (channel order kept). `polar` becomes
  /// CV_8UC3, bearings × radial_bins. Throws std::invalid_argument on a wrong size or type.
  void to_polar(const cv::Mat& mirror, cv::Mat& polar);
  /// `polar`: CV_8UC3, bearings × radial_bins. `mirror` becomes CV_8UC3 of mirror_image size.
  void to_mirror(const cv::Mat& polar, cv::Mat& mirror) const;

 private:
  CameraModel model_;
  cv::Mat map_x_;  // CV_32F, (bearings · 4) × (radial_bins · 4): mirror-image coordinates
  cv::Mat map_y_;
  cv::Mat fine_;
  cv::Mat cell_of_pixel_;  // CV_32S, mirror_image size: polar pixel index, −1 outside
};

}  // namespace habanero::optics
