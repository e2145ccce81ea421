#include "optics/perception_blobs.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace habanero::optics {

BlobDetector::BlobDetector(const CameraModel& model) : model_(model) {
  if (const auto problems = model.validate(); !problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p;
    throw std::invalid_argument("camera model: " + all);
  }
  const double step_phi = 2.0 * std::numbers::pi / model_.bearings;
  column_radius_.resize(model_.radial_bins);
  column_area_.resize(model_.radial_bins);
  for (int i = 0; i < model_.radial_bins; ++i) {
    column_radius_[i] = model_.column_radius(i);
    column_area_[i] = column_radius_[i] * model_.radial_step() * step_phi;
  }
  row_cos_.resize(model_.bearings);
  row_sin_.resize(model_.bearings);
  for (int j = 0; j < model_.bearings; ++j) {
    row_cos_[j] = std::cos(model_.row_bearing(j));
    row_sin_[j] = std::sin(model_.row_bearing(j));
  }
}

int BlobDetector::find(int label) {
  while (parent_[label] != label) {
    parent_[label] = parent_[parent_[label]];
    label = parent_[label];
  }
  return label;
}

void BlobDetector::detect_mirror_image(const cv::Mat& mirror, std::vector<Blob>& blobs) {
  if (!mapper_) mapper_.emplace(model_);
  mapper_->to_polar(mirror, polar_);
  detect(polar_, blobs);
}

void BlobDetector::detect(const cv::Mat& polar, std::vector<Blob>& blobs) {
  blobs.clear();
  const int rows = model_.bearings;
  const int cols = model_.radial_bins;
  if (polar.type() != CV_8UC3 || polar.rows != rows || polar.cols != cols) {
    throw std::invalid_argument("BlobDetector::detect: expected a " + std::to_string(rows) +
                                " x " + std::to_string(cols) +
                                " (bearings x radial bins) 8-bit 3-channel image");
  }
  cv::cvtColor(polar, hsv_, cv::COLOR_RGB2HSV);
  for (int c = 0; c < kBlobColours; ++c) {
    const ColourWindow& w = model_.windows[c];
    if (w.hue_min <= w.hue_max) {
      cv::inRange(hsv_, cv::Scalar(w.hue_min, w.saturation_min, w.value_min),
                  cv::Scalar(w.hue_max, w.saturation_max, w.value_max), mask_);
    } else {  // wraps through hue 0
      cv::inRange(hsv_, cv::Scalar(w.hue_min, w.saturation_min, w.value_min),
                  cv::Scalar(255, w.saturation_max, w.value_max), mask_);
      cv::inRange(hsv_, cv::Scalar(0, w.saturation_min, w.value_min),
                  cv::Scalar(w.hue_max, w.saturation_max, w.value_max), mask_wrap_);
      cv::bitwise_or(mask_, mask_wrap_, mask_);
    }
    if (cv::countNonZero(mask_) == 0) continue;  // the common case: skip the labelling
    const int n = cv::connectedComponents(mask_, labels_, model_.connectivity, CV_32S);

    // The seam: row 0 (bearing 0) and row rows−1 (bearing −Δφ) are neighbours.
    parent_.resize(n);
    for (int k = 0; k < n; ++k) parent_[k] = k;
    const int* first = labels_.ptr<int>(0);
    const int* last = labels_.ptr<int>(rows - 1);
    auto join = [&](int a, int b) {
      if (a == 0 || b == 0) return;
      a = find(a);
      b = find(b);
      if (a != b) parent_[std::max(a, b)] = std::min(a, b);
    };
    for (int i = 0; i < cols; ++i) {
      join(first[i], last[i]);
      if (model_.connectivity == 8) {
        if (i > 0) join(first[i], last[i - 1]);
        if (i + 1 < cols) join(first[i], last[i + 1]);
      }
    }

    sums_.assign(static_cast<std::size_t>(n) * 3, 0.0);
    for (int j = 0; j < rows; ++j) {
      const int* label = labels_.ptr<int>(j);
      for (int i = 0; i < cols; ++i) {
        if (label[i] == 0) continue;
        double* s = &sums_[static_cast<std::size_t>(find(label[i])) * 3];
        const double a = column_area_[i];
        s[0] += a;
        s[1] += a * column_radius_[i] * row_cos_[j];
        s[2] += a * column_radius_[i] * row_sin_[j];
      }
    }
    for (int k = 1; k < n; ++k) {
      if (parent_[k] != k) continue;
      const double* s = &sums_[static_cast<std::size_t>(k) * 3];
      if (s[0] < w.min_area || s[0] > w.max_area) continue;
      const double x = s[1] / s[0];
      const double y = s[2] / s[0];
      Blob blob;
      blob.colour = static_cast<BlobColour>(c);
      blob.area = s[0];
      blob.pixel_radius = std::hypot(x, y);
      blob.angle = std::atan2(y, x);
      blob.distance = model_.distance_at_height(blob.pixel_radius, w.height);
      blobs.push_back(blob);
    }
  }
}

std::vector<Blob> perceive(const cv::Mat& polar, const CameraModel& model) {
  std::vector<Blob> blobs;
  BlobDetector(model).detect(polar, blobs);
  return blobs;
}

std::vector<Blob> perceive_mirror_image(const cv::Mat& mirror, const CameraModel& model) {
  std::vector<Blob> blobs;
  BlobDetector(model).detect_mirror_image(mirror, blobs);
  return blobs;
}

}  // namespace habanero::optics
