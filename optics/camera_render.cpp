#include "optics/camera_render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "core/random.h"
#include "core/simd.h"

namespace habanero::optics {

namespace {

constexpr int kNoiseTableBits = 12;
constexpr int kNoiseTableSize = 1 << kNoiseTableBits;

#if defined(__x86_64__)
// draw()'s floor points for the first `count` columns of a row, 4 at a time: the portable
// loop's (x + d ux, y + d uy) with the same double operations. Returns the columns done.
__attribute__((target("avx2"))) int floor_points_avx2(double x, double y, double ux, double uy,
                                                      const double* distance, int count,
                                                      int first_pixel, Eigen::Vector2d* points,
                                                      int* pixels) {
  const __m256d px = _mm256_set1_pd(x), py = _mm256_set1_pd(y);
  const __m256d dx = _mm256_set1_pd(ux), dy = _mm256_set1_pd(uy);
  const __m128i step = _mm_setr_epi32(0, 1, 2, 3);
  int col = 0;
  for (; col + 4 <= count; col += 4) {
    const __m256d d = _mm256_loadu_pd(distance + col);
    const __m256d xs = _mm256_add_pd(px, _mm256_mul_pd(d, dx));  // x0 x1 x2 x3
    const __m256d ys = _mm256_add_pd(py, _mm256_mul_pd(d, dy));
    const __m256d lo = _mm256_unpacklo_pd(xs, ys);  // x0 y0 x2 y2
    const __m256d hi = _mm256_unpackhi_pd(xs, ys);  // x1 y1 x3 y3
    double* out = points[col].data();
    _mm256_storeu_pd(out, _mm256_permute2f128_pd(lo, hi, 0x20));      // x0 y0 x1 y1
    _mm256_storeu_pd(out + 4, _mm256_permute2f128_pd(lo, hi, 0x31));  // x2 y2 x3 y3
    _mm_storeu_si128(reinterpret_cast<__m128i*>(pixels + col),
                     _mm_add_epi32(_mm_set1_epi32(first_pixel + col), step));
  }
  return col;
}

// draw()'s last loop: radiance = floor reflectance × level scale per channel, the portable
// loop's float multiplications. `rgb` must have one element of padding (16-byte loads).
__attribute__((target("avx2"))) void scale_floor_avx2(const Rgb* rgb, const int* pixels, int n,
                                                      float sr, float sg, float sb, cv::Vec3f* base) {
  const __m128 scale = _mm_setr_ps(sr, sg, sb, 0.0f);
  const __m128i rgb_lanes = _mm_setr_epi32(-1, -1, -1, 0);
  for (int k = 0; k < n; ++k) {
    _mm_maskstore_ps(&base[pixels[k]][0], rgb_lanes, _mm_mul_ps(_mm_loadu_ps(&rgb[k].r), scale));
  }
}
#endif

// A box in its own frame for the slab test: the frame's cos and sin, the viewer's position in it
// and the half sizes (metres).
struct SlabBox {
  double c, s;
  double origin[2];
  double half[2];
};

#if defined(__x86_64__)
// cast_boxes()'s slab test for `n` consecutive rows (world directions ux, uy), 4 at a time:
// the portable loop's operations lane by lane, its comparisons as masks (std::swap, std::min
// and std::max as the same comparisons, so NaN and ties resolve alike). Writes per row whether
// it hits, t0, t1 and the entry axis; returns the rows done (a multiple of 4).
__attribute__((target("avx2"))) int slab_rows_avx2(const SlabBox& box, const double* ux,
                                                   const double* uy, int n, std::uint8_t* hit,
                                                   double* t0_out, double* t1_out, int* axis_out) {
  const __m256d c = _mm256_set1_pd(box.c), s = _mm256_set1_pd(box.s), minus_s = _mm256_set1_pd(-box.s);
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d tiny = _mm256_set1_pd(1e-12);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  int row = 0;
  for (; row + 4 <= n; row += 4) {
    const __m256d x = _mm256_loadu_pd(ux + row), y = _mm256_loadu_pd(uy + row);
    const __m256d dir[2] = {_mm256_add_pd(_mm256_mul_pd(c, x), _mm256_mul_pd(s, y)),
                            _mm256_add_pd(_mm256_mul_pd(minus_s, x), _mm256_mul_pd(c, y))};
    __m256d t0 = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
    __m256d t1 = _mm256_set1_pd(std::numeric_limits<double>::infinity());
    __m256d axis = zero;  // 0.0 or 1.0 per lane
    __m256d miss = zero;
    for (int a = 0; a < 2; ++a) {
      const __m256d degenerate = _mm256_cmp_pd(_mm256_andnot_pd(sign, dir[a]), tiny, _CMP_LT_OQ);
      if (std::abs(box.origin[a]) > box.half[a]) miss = _mm256_or_pd(miss, degenerate);
      const __m256d use = _mm256_xor_pd(degenerate, all);
      __m256d ta = _mm256_div_pd(_mm256_set1_pd(-box.half[a] - box.origin[a]), dir[a]);
      __m256d tb = _mm256_div_pd(_mm256_set1_pd(box.half[a] - box.origin[a]), dir[a]);
      const __m256d swap = _mm256_cmp_pd(ta, tb, _CMP_GT_OQ);
      const __m256d lo = _mm256_blendv_pd(ta, tb, swap);
      const __m256d hi = _mm256_blendv_pd(tb, ta, swap);
      const __m256d later = _mm256_and_pd(use, _mm256_cmp_pd(lo, t0, _CMP_GT_OQ));
      t0 = _mm256_blendv_pd(t0, lo, later);
      axis = _mm256_blendv_pd(axis, _mm256_set1_pd(static_cast<double>(a)), later);
      const __m256d sooner = _mm256_and_pd(use, _mm256_cmp_pd(hi, t1, _CMP_LT_OQ));
      t1 = _mm256_blendv_pd(t1, hi, sooner);
    }
    const __m256d start = _mm256_blendv_pd(t0, zero, _mm256_cmp_pd(t0, zero, _CMP_LT_OQ));
    const __m256d empty = _mm256_cmp_pd(t1, start, _CMP_LT_OQ);
    const int hits = ~_mm256_movemask_pd(_mm256_or_pd(miss, empty)) & 0xf;
    _mm256_storeu_pd(t0_out + row, t0);
    _mm256_storeu_pd(t1_out + row, t1);
    alignas(32) double axes[4];
    _mm256_store_pd(axes, axis);
    for (int lane = 0; lane < 4; ++lane) {
      hit[row + lane] = static_cast<std::uint8_t>((hits >> lane) & 1);
      axis_out[row + lane] = static_cast<int>(axes[lane]);
    }
  }
  return row;
}
#endif

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += (s.empty() ? "" : "; ") + l;
  return s;
}

}  // namespace

OmniCamera::OmniCamera(const CameraModel& model) : model_(model) {
  if (const auto problems = model.validate(); !problems.empty()) {
    throw std::invalid_argument("camera model: " + join(problems));
  }
  max_distance_ = model_.floor_distance(model_.outer_radius);
  column_distance_.resize(model_.radial_bins);
  for (int i = 0; i < model_.radial_bins; ++i) {
    column_distance_[i] = model_.floor_distance(model_.column_radius(i));
  }
  row_cos_.resize(model_.bearings);
  row_sin_.resize(model_.bearings);
  for (int j = 0; j < model_.bearings; ++j) {
    row_cos_[j] = std::cos(model_.row_bearing(j));
    row_sin_[j] = std::sin(model_.row_bearing(j));
  }
  // Quantiles at the centres of 4096 equal-probability bins: an exact Gaussian shape drawn with
  // 12 random bits per sample, tails cut at 3.5 sigma (ample for 8-bit sensor noise).
  noise_table_.resize(kNoiseTableSize);
  for (int k = 0; k < kNoiseTableSize; ++k) {
    noise_table_[k] =
        static_cast<float>(model_.noise.pixel_sigma * core::normal_quantile((k + 0.5) / kNoiseTableSize));
  }
  hits_.resize(static_cast<std::size_t>(model_.bearings) * kMaxHits);
  row_ux_.resize(model_.bearings);
  row_uy_.resize(model_.bearings);
  slab_hit_.resize(model_.bearings);
  slab_t0_.resize(model_.bearings);
  slab_t1_.resize(model_.bearings);
  slab_axis_.resize(model_.bearings);
  hit_count_.resize(model_.bearings);
  const int pixels = model_.bearings * model_.radial_bins;
  floor_points_.reserve(pixels);
  floor_pixels_.reserve(pixels);
  floor_rgb_.reserve(pixels + 1);
  radiance_.create(model_.bearings, model_.radial_bins, CV_32FC3);
  // BlobDetector::classify()'s first test, over every window: value >= the lowest value_min,
  // spread · 255 >= (the lowest saturation_min − 1) · value.
  saturation_floor_ = 255;
  value_floor_ = 255;
  for (const ColourWindow& w : model_.windows) {
    saturation_floor_ = std::min(saturation_floor_, w.saturation_min);
    value_floor_ = std::min(value_floor_, w.value_min);
  }
  saturation_floor_ = std::max(0, saturation_floor_ - 1);
  for (const float v : noise_table_) noise_bound_ = std::max(noise_bound_, std::abs(v));
}

void OmniCamera::render(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out) {
  frame(scene, pose, out, nullptr);
}

void OmniCamera::render(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out,
                        core::RandomStream& noise) {
  frame(scene, pose, out, model_.noise.enabled ? &noise : nullptr);
}

void OmniCamera::render_for_blobs(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out,
                                  core::RandomStream& noise) {
  frame(scene, pose, out, model_.noise.enabled ? &noise : nullptr, true);
}

void OmniCamera::render_for_blobs(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out) {
  frame(scene, pose, out, nullptr, true);
}

void OmniCamera::render(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out,
                        std::uint64_t seed) {
  core::RandomStream noise(seed);
  render(scene, pose, out, noise);
}

double fast_angle::atan2(double y, double x) {
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  const double hi = std::max(ax, ay);
  if (hi == 0.0) return 0.0;
  const double a = std::min(ax, ay) / hi;  // in [0, 1]
  double r = 0.25 * std::numbers::pi * a - a * (a - 1.0) * (0.2447 + 0.0663 * a);
  if (ay > ax) r = 0.5 * std::numbers::pi - r;
  if (x < 0.0) r = std::numbers::pi - r;
  return y < 0.0 ? -r : r;
}

double fast_angle::asin_upper(double x) {
  if (x >= 0.9) return 0.5 * std::numbers::pi;  // the bound exceeds π/2 from x ≈ 0.92 on
  return x + x * x * x / (6.0 * (1.0 - x * x));
}

bool OmniCamera::row_span(const ViewerPose& pose, double cx, double cy, double radius, int* first,
                          int* count) const {
  // A superset of the rows whose ray can meet the circle (every row is then tested exactly): an
  // over-estimated half-width and a bearing known to kAtan2Error, so no libm call per object.
  const double dx = cx - pose.x;
  const double dy = cy - pose.y;
  const double distance = std::sqrt(dx * dx + dy * dy);
  // Beyond the image's outer edge (with a margin for the rounding of the distance).
  if (distance - radius > max_distance_ * (1.0 + 1e-9)) return false;
  const int n = model_.bearings;
  if (distance <= radius) {  // the viewer is inside the bounding circle: any row may hit
    *first = 0;
    *count = n;
    return true;
  }
  const double half_width = fast_angle::asin_upper(radius / distance) + fast_angle::kAtan2Error;
  const double bearing = fast_angle::atan2(dy, dx) - pose.yaw;
  const double step = 2.0 * std::numbers::pi / n;
  const int lo = static_cast<int>(std::ceil((bearing - half_width) / step));
  const int hi = static_cast<int>(std::floor((bearing + half_width) / step));
  if (hi < lo) return false;  // thinner than a row: falls between two rays
  *count = std::min(hi - lo + 1, n);
  *first = ((lo % n) + n) % n;
  return true;
}

void OmniCamera::add_hit(int row, const Hit& hit) {
  Hit* list = &hits_[static_cast<std::size_t>(row) * kMaxHits];
  int& count = hit_count_[row];
  int k = 0;
  if (count < kMaxHits) {
    k = count++;
  } else {
    if (list[kMaxHits - 1].t_in <= hit.t_in) return;
    k = kMaxHits - 1;
  }
  // Insertion keeps the row sorted by entry distance; the farthest falls off a full list.
  while (k > 0 && list[k - 1].t_in > hit.t_in) {
    list[k] = list[k - 1];
    --k;
  }
  list[k] = hit;
}

void OmniCamera::cast_boxes(const CameraScene& scene, const ViewerPose& pose) {
  const double h = model_.height;
  [[maybe_unused]] const bool wide = core::simd::avx2();
  if (box_trig_.size() != scene.boxes.size()) box_trig_.resize(scene.boxes.size());
  for (std::size_t b = 0; b < scene.boxes.size(); ++b) {
    const SceneBox& box = scene.boxes[b];
    const double bottom = box.z - 0.5 * box.size_z;
    const double top = box.z + 0.5 * box.size_z;
    if (top <= 0.0 || bottom >= h) continue;  // under the floor or above every ray
    BoxTrig& trig = box_trig_[b];
    if (trig.yaw != box.yaw || trig.size_x != box.size_x || trig.size_y != box.size_y) {
      trig = {box.yaw, box.size_x, box.size_y, std::cos(box.yaw), std::sin(box.yaw),
              0.5 * std::hypot(box.size_x, box.size_y)};
    }
    int first = 0, count = 0;
    if (!row_span(pose, box.x, box.y, trig.radius, &first, &count)) continue;
    Occluder occ;
    occ.bottom = static_cast<float>(bottom);
    occ.top = static_cast<float>(top);
    occ.top_descent = 1.0 - occ.top / h;
    occ.body = levels(box.body, model_.illumination);
    const bool lit = box.has_leds && box.led_band_height > 0.0;
    if (lit) {
      occ.led = levels(box.led, model_.led_radiance);
      occ.led_lo = static_cast<float>(box.led_height - 0.5 * box.led_band_height);
      occ.led_hi = static_cast<float>(box.led_height + 0.5 * box.led_band_height);
    }
    const int index = static_cast<int>(occluders_.size());
    occluders_.push_back(occ);

    // Viewer and ray directions in the box's frame; a slab test per row.
    const double c = trig.cos_yaw;
    const double s = trig.sin_yaw;
    const double ox = c * (pose.x - box.x) + s * (pose.y - box.y);
    const double oy = -s * (pose.x - box.x) + c * (pose.y - box.y);
    const double half[2] = {0.5 * box.size_x, 0.5 * box.size_y};
    const double origin[2] = {ox, oy};
    const int long_axis = box.size_x >= box.size_y ? 0 : 1;
    const double length = 2.0 * half[long_axis];
    // The hit of a row whose slab test passed: entry and exit distances, the LED patch test.
    auto add_box_hit = [&](int row, double t0, double t1, int entry_axis) {
      Hit hit;
      hit.t_in = static_cast<float>(std::max(t0, 0.0));
      hit.t_out = static_cast<float>(t1);
      hit.occluder = index;
      if (lit) {
        if (box.led_count <= 0) {
          hit.led = true;
        } else if (entry_axis != long_axis && t0 >= 0.0) {
          // Entered through a long face: is the point along it inside one of the patches?
          const double ux = row_ux_[row];
          const double uy = row_uy_[row];
          const double dir[2] = {c * ux + s * uy, -s * ux + c * uy};
          const double along = origin[long_axis] + t0 * dir[long_axis];
          const double pitch = length / box.led_count;
          const int k = std::clamp(static_cast<int>(std::floor((along + 0.5 * length) / pitch)), 0,
                                   box.led_count - 1);
          const double centre = -0.5 * length + (k + 0.5) * pitch;
          hit.led = std::abs(along - centre) <= 0.5 * box.led_width;
        }
      }
      add_hit(row, hit);
    };
    // Rows first..first+count−1, wrapping: at most two runs of consecutive rows.
    const int n_rows = model_.bearings;
    const int runs[2][2] = {{first, std::min(first + count, n_rows)},
                            {0, std::max(0, first + count - n_rows)}};
    for (const auto& run : runs) {
      int row = run[0];
#if defined(__x86_64__)
      if (wide && run[1] - row >= 4) {
        const SlabBox slab{c, s, {origin[0], origin[1]}, {half[0], half[1]}};
        const int done = slab_rows_avx2(slab, row_ux_.data() + row, row_uy_.data() + row,
                                        run[1] - row, slab_hit_.data(), slab_t0_.data(),
                                        slab_t1_.data(), slab_axis_.data());
        for (int r = 0; r < done; ++r) {
          if (slab_hit_[r]) add_box_hit(row + r, slab_t0_[r], slab_t1_[r], slab_axis_[r]);
        }
        row += done;
      }
#endif
      for (; row < run[1]; ++row) {
        // World direction of the row, then into the box frame.
        const double ux = row_ux_[row];
        const double uy = row_uy_[row];
        const double dir[2] = {c * ux + s * uy, -s * ux + c * uy};
        double t0 = -std::numeric_limits<double>::infinity();
        double t1 = std::numeric_limits<double>::infinity();
        int entry_axis = 0;
        bool miss = false;
        for (int a = 0; a < 2; ++a) {
          if (std::abs(dir[a]) < 1e-12) {
            if (std::abs(origin[a]) > half[a]) miss = true;
            continue;
          }
          double ta = (-half[a] - origin[a]) / dir[a];
          double tb = (half[a] - origin[a]) / dir[a];
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) {
            t0 = ta;
            entry_axis = a;
          }
          t1 = std::min(t1, tb);
        }
        if (miss || t1 < std::max(t0, 0.0)) continue;
        add_box_hit(row, t0, t1, entry_axis);
      }
    }
  }
}

void OmniCamera::cast_cylinders(const CameraScene& scene, const ViewerPose& pose) {
  const double h = model_.height;
  for (const SceneCylinder& cyl : scene.cylinders) {
    if (cyl.top <= 0.0 || cyl.bottom >= h || cyl.radius <= 0.0) continue;
    const double fx = pose.x - cyl.x;
    const double fy = pose.y - cyl.y;
    const double cc = fx * fx + fy * fy - cyl.radius * cyl.radius;
    if (cc <= 0.0) continue;  // the viewer stands inside it: it is the viewer's own body
    int first = 0, count = 0;
    if (!row_span(pose, cyl.x, cyl.y, cyl.radius, &first, &count)) continue;
    Occluder occ;
    occ.bottom = static_cast<float>(cyl.bottom);
    occ.top = static_cast<float>(cyl.top);
    occ.top_descent = 1.0 - occ.top / h;
    occ.body = levels(cyl.colour, model_.illumination);
    const int index = static_cast<int>(occluders_.size());
    occluders_.push_back(occ);
    for (int r = 0; r < count; ++r) {
      const int row = (first + r) % model_.bearings;
      const double ux = row_ux_[row];
      const double uy = row_uy_[row];
      const double b = fx * ux + fy * uy;
      const double disc = b * b - cc;
      if (disc < 0.0 || b >= 0.0) continue;  // misses, or lies behind (cc > 0: both roots < 0)
      const double root = std::sqrt(disc);
      Hit hit;
      hit.t_in = static_cast<float>(-b - root);
      hit.t_out = static_cast<float>(-b + root);
      hit.occluder = index;
      add_hit(row, hit);
    }
  }
}

void OmniCamera::draw(const CameraScene& scene, const ViewerPose& pose,
                      std::optional<float> blob_noise) {
  if (scene.floor == nullptr) throw std::invalid_argument("OmniCamera::render: scene has no floor");
  occluders_.clear();
  std::fill(hit_count_.begin(), hit_count_.end(), 0);
  // Every row's world direction, once for the casts and the floor.
  {
    const double c = std::cos(pose.yaw);
    const double s = std::sin(pose.yaw);
    for (int row = 0; row < model_.bearings; ++row) {
      row_ux_[row] = c * row_cos_[row] - s * row_sin_[row];
      row_uy_[row] = s * row_cos_[row] + c * row_sin_[row];
    }
  }
  cast_boxes(scene, pose);
  cast_cylinders(scene, pose);

  const int rows = model_.bearings;
  const int cols = model_.radial_bins;
  const double h = model_.height;
  const double* distance = column_distance_.data();
  [[maybe_unused]] const bool wide = core::simd::avx2();
  // Sized for the worst case (all floor) once; filled by index.
  floor_points_.resize(static_cast<std::size_t>(rows) * cols);
  floor_pixels_.resize(floor_points_.size());
  int n_floor = 0;
  for (int row = 0; row < rows; ++row) {
    const double ux = row_ux_[row];
    const double uy = row_uy_[row];
    const Hit* hits = &hits_[static_cast<std::size_t>(row) * kMaxHits];
    const int n_hits = hit_count_[row];
    // Columns nearer than the first footprint see the floor whatever the heights.
    const float first_hit = n_hits > 0 ? hits[0].t_in : std::numeric_limits<float>::infinity();
    auto* pixel = radiance_.ptr<cv::Vec3f>(row);
    int col = 0;
#if defined(__x86_64__)
    if (wide) {
      // Columns nearer than the first hit, 4 at a time.
      // (The column distances increase: the first one beyond the hit by bisection.)
      const int nearer = static_cast<int>(
          std::upper_bound(distance, distance + cols, static_cast<double>(first_hit)) - distance);
      col = floor_points_avx2(pose.x, pose.y, ux, uy, distance, nearer, row * cols,
                              floor_points_.data() + n_floor, floor_pixels_.data() + n_floor);
      n_floor += col;
    }
#endif
    for (; col < cols; ++col) {
      const double d = distance[col];
      const Rgb* colour = nullptr;
      if (d > first_hit) {
        for (int k = 0; k < n_hits; ++k) {
          const Hit& hit = hits[k];
          if (hit.t_in >= d) break;  // the floor comes first; later hits are farther still
          const Occluder& occ = occluders_[hit.occluder];
          // The ray falls linearly from h at the camera to 0 at floor distance d.
          const double z = h * (1.0 - hit.t_in / d);
          if (z > occ.top) {
            // Passes over the side: onto the top face if it descends to it inside the footprint.
            if (d * occ.top_descent <= hit.t_out) {
              colour = &occ.body;
              break;
            }
            continue;
          }
          if (z >= occ.bottom) {
            colour = hit.led && z >= occ.led_lo && z <= occ.led_hi ? &occ.led : &occ.body;
            break;
          }
          // Under a raised object: it cannot see the underside, go on.
        }
      }
      if (colour != nullptr) {
        pixel[col] = cv::Vec3f(colour->r, colour->g, colour->b);
      } else {
        floor_points_[n_floor] = Eigen::Vector2d(pose.x + d * ux, pose.y + d * uy);
        floor_pixels_[n_floor] = row * cols + col;
        ++n_floor;
      }
    }
  }
  floor_points_.resize(n_floor);
  floor_pixels_.resize(n_floor);
  floor_rgb_.resize(n_floor + 1);  // one of padding for scale_floor_avx2
  auto* base = radiance_.ptr<cv::Vec3f>(0);
  const float light = static_cast<float>(model_.illumination);
  const float sr = light * level_scale_[0];
  const float sg = light * level_scale_[1];
  const float sb = light * level_scale_[2];
  const std::span<Rgb> floor_rgb(floor_rgb_.data(), n_floor);
  // A blobs frame may draw black where the bound excludes the floor: only if it excludes black.
  const BlobBound bound{{sr, sg, sb}, blob_noise.value_or(0.0f), saturation_floor_, value_floor_};
  if (blob_noise && bound.excludes(Rgb{})) {
    scene.floor->reflectance_for_blobs(floor_points_, floor_rgb, bound);
  } else {
    scene.floor->reflectance(floor_points_, floor_rgb);
  }
#if defined(__x86_64__)
  if (wide) {
    scale_floor_avx2(floor_rgb_.data(), floor_pixels_.data(), n_floor, sr, sg, sb, base);
    return;
  }
#endif
  for (int k = 0; k < n_floor; ++k) {
    const Rgb& r = floor_rgb_[k];
    base[floor_pixels_[k]] = cv::Vec3f(r.r * sr, r.g * sg, r.b * sb);
  }
}

void OmniCamera::frame(const CameraScene& scene, const ViewerPose& pose, cv::Mat& out,
                       core::RandomStream* noise, bool blobs) {
  const CameraNoise& nm = model_.noise;
  // Gains first: auto-exposure and white balance act on the whole frame.
  double gain[3] = {1.0, 1.0, 1.0};
  if (noise != nullptr) {
    const double exposure_gain = std::max(0.0, 1.0 + nm.gain_sigma * noise->gaussian());
    for (double& g : gain) {
      g = exposure_gain * std::max(0.0, 1.0 + nm.white_balance_sigma * noise->gaussian());
    }
  }
  for (int c = 0; c < 3; ++c) {
    level_scale_[c] = static_cast<float>(255.0 * model_.exposure * gain[c]);
  }
  const bool blurred = noise != nullptr && nm.blur_sigma > 0.0;
  const bool pixel_noise = noise != nullptr && nm.pixel_sigma > 0.0;
  // A render_for_blobs() frame, with the largest noise a level of it gets; the blur mixes
  // neighbours, so a blurred frame is drawn as render() draws it.
  std::optional<float> blob_noise;
  if (blobs && !blurred) blob_noise = pixel_noise ? noise_bound_ : 0.0f;
  draw(scene, pose, blob_noise);
  cv::Mat* levels = &radiance_;
  if (blurred) {
    blur();
    levels = &blurred_;
  }
  if (pixel_noise) {
    add_pixel_noise(*levels, out, *noise);
  } else {
    // Saturating, round-to-nearest conversion to 8 bits (SIMD in OpenCV).
    levels->convertTo(out, CV_8U);
  }
}

void OmniCamera::blur() {
  // The blur is given in real-image pixels; in the polar layout it becomes a radial sigma of
  // blur / step columns and a bearing sigma of blur / (ρ Δφ) rows, taken at the annulus's mid
  // radius (an approximation: the true angular extent shrinks with ρ). Rows wrap around.
  const double sigma = model_.noise.blur_sigma;
  const double mid = 0.5 * (model_.inner_radius() + model_.outer_radius);
  const double sigma_col = sigma / model_.radial_step();
  const double sigma_row = sigma / (mid * 2.0 * std::numbers::pi / model_.bearings);
  const int half_rows = std::min(model_.bearings, static_cast<int>(std::ceil(3.0 * sigma_row)));
  const int half_cols = static_cast<int>(std::ceil(3.0 * sigma_col));
  cv::copyMakeBorder(radiance_, padded_, half_rows, half_rows, 0, 0, cv::BORDER_WRAP);
  cv::GaussianBlur(padded_, blurred_, cv::Size(2 * half_cols + 1, 2 * half_rows + 1), sigma_col,
                   sigma_row, cv::BORDER_REPLICATE);
  blurred_ = blurred_.rowRange(half_rows, half_rows + model_.bearings).clone();
}

namespace {

// SplitMix64 (Steele, Lea & Flood 2014): the pixel noise's generator.
inline std::uint64_t split_mix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr int kNoisePerDraw = 64 / kNoiseTableBits;  // table indices per draw

// The portable loop: level k += table[index k], index k the 12-bit field k % 5 of draw k / 5.
void add_noise_portable(float* v, int n, const float* table, std::uint64_t& state) {
  int k = 0;
  for (; k + kNoisePerDraw <= n; k += kNoisePerDraw) {
    std::uint64_t bits = split_mix(state);
    for (int j = 0; j < kNoisePerDraw; ++j, bits >>= kNoiseTableBits) {
      v[k + j] += table[bits & (kNoiseTableSize - 1)];
    }
  }
  std::uint64_t bits = split_mix(state);
  for (; k < n; ++k, bits >>= kNoiseTableBits) v[k] += table[bits & (kNoiseTableSize - 1)];
}

#if defined(__x86_64__)
// table[f[0..3]] as one vector.
__attribute__((target("avx2"), always_inline)) inline __m128 noise_quad(const float* table,
                                                                        const std::uint32_t* f) {
  __m128 x = _mm_load_ss(table + f[0]);
  x = _mm_insert_ps(x, _mm_load_ss(table + f[1]), 0x10);
  x = _mm_insert_ps(x, _mm_load_ss(table + f[2]), 0x20);
  return _mm_insert_ps(x, _mm_load_ss(table + f[3]), 0x30);
}

// The same noise, 40 levels (8 draws) at a time, and their 8-bit conversion in the same pass:
// the table's values for 8 levels gathered by scalar loads into one vector (faster than a
// gather on this project's CPUs), one float addition per level as in the portable loop, and
// convertTo's own conversion (round to nearest even, saturate to 16 then 8 bits: OpenCV's
// v_round, v_pack, v_pack_u), so the same levels and the same bytes. Returns the levels done
// (a multiple of 40); the caller finishes the rest from `state`.
__attribute__((target("avx2"))) int add_noise_and_convert_avx2(float* v, std::uint8_t* out, int n,
                                                               const float* table,
                                                               std::uint64_t& state) {
  constexpr int kBlock = 8 * kNoisePerDraw;
  static_assert(kBlock == 40, "8 draws of 5 indices");
  alignas(32) std::uint32_t index[kBlock];
  int k = 0;
  for (; k + kBlock <= n; k += kBlock) {
    for (int d = 0; d < 8; ++d) {
      std::uint64_t bits = split_mix(state);
      for (int j = 0; j < kNoisePerDraw; ++j, bits >>= kNoiseTableBits) {
        index[kNoisePerDraw * d + j] = static_cast<std::uint32_t>(bits & (kNoiseTableSize - 1));
      }
    }
    for (int q = 0; q < kBlock / 8; ++q) {
      const std::uint32_t* i = index + 8 * q;
      const __m256 noise = _mm256_insertf128_ps(_mm256_castps128_ps256(noise_quad(table, i)),
                                                noise_quad(table, i + 4), 1);
      float* const level = v + k + 8 * q;
      const __m256 noisy = _mm256_add_ps(_mm256_loadu_ps(level), noise);
      _mm256_storeu_ps(level, noisy);
      const __m256i rounded = _mm256_cvtps_epi32(noisy);
      const __m128i words = _mm_packs_epi32(_mm256_castsi256_si128(rounded),
                                            _mm256_extracti128_si256(rounded, 1));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + k + 8 * q), _mm_packus_epi16(words, words));
    }
  }
  return k;
}
#endif

}  // namespace

void OmniCamera::add_pixel_noise(cv::Mat& levels, cv::Mat& out, core::RandomStream& noise) const {
  // The frame's pixel noise comes from an inline SplitMix64 seeded by one draw of the caller's
  // stream: the stream advances by one value per frame whatever the resolution, and a pixel
  // costs no out-of-line call. Five 12-bit table indices per draw.
  std::uint64_t state = noise.next_u64();
  float* v = levels.ptr<float>(0);  // radiance_ and blurred_ are continuous
  const int n = static_cast<int>(levels.total()) * 3;
  const float* table = noise_table_.data();
#if defined(__x86_64__)
  out.create(levels.size(), CV_8UC3);
  // The fused pass writes the frame as one run of bytes: not into a view of a larger image
  // (a caller's ROI, which create() keeps), which convertTo fills row by row.
  if (core::simd::avx2() && out.isContinuous()) {
    std::uint8_t* o = out.ptr<std::uint8_t>(0);
    const int done = add_noise_and_convert_avx2(v, o, n, table, state);
    add_noise_portable(v + done, n - done, table, state);
    for (int k = done; k < n; ++k) o[k] = cv::saturate_cast<std::uint8_t>(v[k]);
    return;
  }
#endif
  add_noise_portable(v, n, table, state);
  // Saturating, round-to-nearest conversion to 8 bits (SIMD in OpenCV).
  levels.convertTo(out, CV_8U);
}

}  // namespace habanero::optics
