#pragma once
// Rendering the omnidirectional camera's image (polar layout, camera_model.h) of a CameraScene.
//
// Cost model: a frame is one pass over the image's bearing rows. Each object is first culled
// to the rows its bounding circle spans (one atan2 per object), and only those rows get an
// exact 2-D ray cast (slab test for boxes, quadratic for circles); walls and robots are upright,
// so that 2-D cast decides, for every pixel of the row, whether its ray meets the object's
// side (at the height the ray has there), passes over it onto its top or beyond, or reaches the
// floor first. Floor pixels are collected over the whole frame and resolved by one call to the
// FloorAppearance. Pixel → ray tables (floor distance per radial column, direction per bearing
// row in the robot frame) are built once; a frame costs a rotation by the viewer's yaw plus the
// look-ups. Objects whose footprints overlap (a box standing on a box) are not resolved against
// each other: the nearer footprint along the ray wins.
//
// One OmniCamera keeps its scratch buffers between frames: use one per thread (or per robot).
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/random.h"
#include "optics/camera_model.h"
#include "optics/camera_scene.h"

namespace habanero::optics {

/// Cheap angle bounds for culling (OmniCamera::row_span); the rows they select are then tested
/// exactly, so only their bounds matter.
namespace fast_angle {
/// atan2(y, x) within kAtan2Error radians (Rajan, Wang, Inkol & Joyal, "Efficient
/// approximations for the arctangent function", IEEE SP Magazine 2006: π/4 a − a(a − 1)(0.2447 +
/// 0.0663 a) on [0, 1], max error 0.0015 rad; test FastAngle.*), in (−π, π].
double atan2(double y, double x);
inline constexpr double kAtan2Error = 0.002;
/// An upper bound of asin(x) for x in [0, 1]: x + x³ / (6 (1 − x²)), capped at π/2 (every
/// coefficient of asin's series after the first is at most 1/6).
double asin_upper(double x);
}  // namespace fast_angle

class OmniCamera {
 public:
  /// Throws std::invalid_argument listing the model's problems (CameraModel::validate()).
  explicit OmniCamera(const CameraModel& model);

  const CameraModel& model() const { return model_; }

  /// Renders the noise-free image: `out` becomes CV_8UC3, RGB channel order (not OpenCV's
  /// default BGR), model().bearings rows × model().radial_bins columns. Deterministic.
  /// Throws std::invalid_argument if the scene has no floor.
  void render(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out);
  /// Renders with the model's noise, drawn from `noise` (the robot's camera stream, advanced by
  /// the frame). With the model's noise disabled this is the noise-free image and `noise` is not
  /// touched.
  void render(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out,
              core::RandomStream& noise);
  /// The same with a stream seeded by `seed` for this frame only.
  void render(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out, std::uint64_t seed);

  /// A frame for BlobDetector::detect() with this camera's model only: render()'s image with
  /// the same noise, except that floor pixels no colour window can take whatever their noise
  /// (BlobBound: the white or the black floor, mostly) may be drawn black instead, where the
  /// floor knows that cheaply (FloorAppearance::reflectance_for_blobs). A black pixel plus its
  /// noise is in no window either, so the image has the same pixels in each window and the
  /// same blobs, sooner. Where the frame's bound does not exclude black itself (a window that
  /// takes dark pixels, or noise reaching the lowest value_min), or the frame is blurred, this
  /// is render().
  void render_for_blobs(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out,
                        core::RandomStream& noise);
  /// The same for the noise-free render().
  void render_for_blobs(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out);

  /// Floor samples the last frame asked the FloorAppearance for (for benchmarks).
  int last_floor_samples() const { return static_cast<int>(floor_points_.size()); }
  /// The last frame's levels before quantisation (CV_32FC3, bearings × radial bins; with noise,
  /// after it when there is no blur): for tests that compare frames bit for bit.
  const cv::Mat& last_levels() const { return radiance_; }

 private:
  // An object in view this frame, with what the per-pixel test needs.
  struct Occluder {
    float bottom = 0.0f;  // metres above the floor
    float top = 0.0f;
    Rgb body;             // radiance of the sides and top
    Rgb led;              // radiance of the lit band
    float led_lo = 0.0f;  // band, metres above the floor
    float led_hi = 0.0f;
    // 1 − top / h (h the camera height): a ray reaches the top's height at this fraction of
    // its floor distance.
    double top_descent = 0.0;
  };
  // Where one bearing row's ray crosses one occluder's footprint.
  struct Hit {
    float t_in = 0.0f;  // horizontal distances from the viewer, metres
    float t_out = 0.0f;
    int occluder = 0;
    bool led = false;  // the side hit at t_in lies in a lit LED's horizontal extent
  };
  static constexpr int kMaxHits = 8;  // per row; more than 8 objects along a ray: keep nearest

  // One frame: per-frame gains, radiance, blur, pixel noise, 8-bit conversion. No noise at all
  // when `noise` is null.
  // `blobs`: a render_for_blobs() frame.
  void frame(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out,
             core::RandomStream* noise, bool blobs = false);
  // Fills radiance_ with each pixel's level before noise and quantisation (255 · exposure ·
  // gains · radiance). With `blob_noise` (a render_for_blobs() frame: the largest pixel noise
  // it gets), floor pixels the BlobBound excludes may be black.
  void draw(const CameraScene& scene, const ViewerPose& pose, std::optional<float> blob_noise);
  void cast_boxes(const CameraScene& scene, const ViewerPose& pose);
  void cast_cylinders(const CameraScene& scene, const ViewerPose& pose);
  void add_hit(int row, const Hit& hit);
  // Rows [first, last] (may wrap, may be all) the bounding circle (centre, radius) spans.
  bool row_span(const ViewerPose& pose, double cx, double cy, double radius, int* first,
                int* count) const;
  // 8-bit levels of a surface or LED colour times `factor` (illumination or LED radiance).
  Rgb levels(const Rgb& colour, double factor) const {
    return {static_cast<float>(colour.r * factor) * level_scale_[0],
            static_cast<float>(colour.g * factor) * level_scale_[1],
            static_cast<float>(colour.b * factor) * level_scale_[2]};
  }
  void blur();
  // Adds the pixel noise to `levels` and converts them to 8 bits into `out` (CV_8UC3).
  void add_pixel_noise(cv::Mat& levels, cv::Mat& out, core::RandomStream& noise) const;

  CameraModel model_;
  double max_distance_ = 0.0;            // floor distance at the outer edge, metres
  std::vector<double> column_distance_;  // floor distance of each radial column, metres
  std::vector<double> row_cos_;          // bearing of each row, robot frame
  std::vector<double> row_sin_;
  std::vector<double> row_ux_;           // this frame's world direction of each row
  std::vector<double> row_uy_;
  // cast_boxes()'s per-row slab results of one box (AVX2 path).
  std::vector<std::uint8_t> slab_hit_;
  std::vector<double> slab_t0_;
  std::vector<double> slab_t1_;
  std::vector<int> slab_axis_;
  std::vector<float> noise_table_;  // 4096 quantiles of N(0, pixel_sigma²)
  // render_for_blobs(): BlobDetector::classify()'s widest window test (BlobBound) and the
  // noise table's largest magnitude.
  int saturation_floor_ = 0;
  int value_floor_ = 0;
  float noise_bound_ = 0.0f;

  // Per-frame scratch, kept to avoid reallocating.
  std::vector<Occluder> occluders_;
  // Per scene box, its yaw's cosine and sine and its bounding radius, recomputed only when the
  // box's yaw or size changes (arena blocks never move: three libm calls saved per box and
  // frame).
  struct BoxTrig {
    double yaw = 0.0, size_x = -1.0, size_y = -1.0;
    double cos_yaw = 1.0, sin_yaw = 0.0, radius = 0.0;
  };
  std::vector<BoxTrig> box_trig_;
  std::vector<Hit> hits_;  // kMaxHits per row, sorted by t_in
  std::vector<int> hit_count_;
  std::vector<Eigen::Vector2d> floor_points_;
  std::vector<int> floor_pixels_;
  std::vector<Rgb> floor_rgb_;
  std::array<float, 3> level_scale_{};  // this frame's 255 · exposure · gain_c
  cv::Mat radiance_;                    // CV_32FC3, in 8-bit levels
  cv::Mat padded_;
  cv::Mat blurred_;
};

}  // namespace habanero::optics
