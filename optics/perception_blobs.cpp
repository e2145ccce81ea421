#include "optics/perception_blobs.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "core/simd.h"

namespace habanero::optics {

namespace {

// OpenCV's fixed-point precision for 8-bit RGB → HSV.
constexpr int kHsvShift = 12;
constexpr int kHsvHalf = 1 << (kHsvShift - 1);

#if defined(__x86_64__)
// classify()'s pass 2 on 8 pixels at a time, every pixel (not only the candidates: a
// non-candidate's bits are masked to 0, as the portable loop leaves them). The same integer
// arithmetic as the portable loop, hence the same bits. Returns the number of pixels done (a
// multiple of 8); ORs the bits found into *present.
__attribute__((target("avx2"))) int exact_windows_avx2(
    int n, const std::uint8_t* r, const std::uint8_t* g, const std::uint8_t* b,
    const std::uint16_t* value_diff, std::uint8_t* out,
    const std::uint8_t* hue_windows, const std::uint8_t* saturation_value_windows,
    unsigned* present) {
  const __m256i low_byte = _mm256_set1_epi32(0xff);
  const __m256i half = _mm256_set1_epi32(kHsvHalf);
  const __m256i full_turn = _mm256_set1_epi32(180);
  const __m256i zero = _mm256_setzero_si256();
  const __m256i ones = _mm256_set1_epi32(-1);
  __m256i found = zero;
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    std::uint64_t any_candidate;
    std::memcpy(&any_candidate, out + x, sizeof any_candidate);
    if (any_candidate == 0) continue;  // no pixel can be in a window: their bits stay 0
    const __m256i red = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(r + x)));
    const __m256i green = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(g + x)));
    const __m256i blue = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(b + x)));
    const __m256i vd = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(value_diff + x)));
    const __m256i v = _mm256_srli_epi32(vd, 8);
    const __m256i diff = _mm256_and_si256(vd, low_byte);
    const __m256i is_red = _mm256_cmpeq_epi32(v, red);
    const __m256i is_green = _mm256_andnot_si256(is_red, _mm256_cmpeq_epi32(v, green));
    const __m256i is_blue = _mm256_xor_si256(_mm256_or_si256(is_red, is_green), ones);
    const __m256i diff2 = _mm256_add_epi32(diff, diff);
    const __m256i h_red = _mm256_sub_epi32(green, blue);
    const __m256i h_green = _mm256_add_epi32(_mm256_sub_epi32(blue, red), diff2);
    const __m256i h_blue = _mm256_add_epi32(_mm256_sub_epi32(red, green), _mm256_add_epi32(diff2, diff2));
    __m256i hue = _mm256_or_si256(
        _mm256_or_si256(_mm256_and_si256(is_red, h_red), _mm256_and_si256(is_green, h_green)),
        _mm256_and_si256(is_blue, h_blue));
    // hue_divisor[diff] = cvRound(737280 / (6 diff)) without the table: the float quotient of
    // two exact floats, rounded to nearest. It is the table's value for every diff in 1..255:
    // the exact quotient lies at least 1/(2 diff) from a half-integer (245760 − (2k+1) diff is
    // a non-zero integer) and float rounds it by at most 0.0073/diff. diff = 0 gives 0.
    // (diff 0 divides by 6 instead of 0, so no lane raises a floating-point exception.)
    const __m256i divisor_of = _mm256_max_epi32(diff, _mm256_set1_epi32(1));
    const __m256 quotient = _mm256_div_ps(_mm256_set1_ps(737280.0f),
                                          _mm256_mul_ps(_mm256_set1_ps(6.0f), _mm256_cvtepi32_ps(divisor_of)));
    const __m256i divisor =
        _mm256_andnot_si256(_mm256_cmpeq_epi32(diff, zero), _mm256_cvtps_epi32(quotient));
    hue = _mm256_srai_epi32(_mm256_add_epi32(_mm256_mullo_epi32(hue, divisor), half), kHsvShift);
    hue = _mm256_add_epi32(hue, _mm256_and_si256(full_turn, _mm256_cmpgt_epi32(zero, hue)));
    // The window tables by scalar loads: on this project's CPUs (AMD Zen 4) eight loads beat a
    // gather, whose bytes would also need masking.
    alignas(32) std::uint32_t h[8];
    alignas(32) std::uint32_t i[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(h), hue);
    _mm256_store_si256(reinterpret_cast<__m256i*>(i), vd);
    auto window = [&](int lane) { return hue_windows[h[lane]] & saturation_value_windows[i[lane]]; };
    const __m256i in_windows = _mm256_setr_epi32(window(0), window(1), window(2), window(3),
                                                 window(4), window(5), window(6), window(7));
    const __m256i candidate = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(out + x)));
    const __m256i bits = _mm256_and_si256(in_windows, _mm256_sub_epi32(zero, candidate));
    found = _mm256_or_si256(found, bits);
    const __m128i words = _mm_packus_epi32(_mm256_castsi256_si128(bits), _mm256_extracti128_si256(bits, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + x), _mm_packus_epi16(words, words));
  }
  alignas(32) std::uint32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), found);
  for (const std::uint32_t lane : lanes) *present |= lane;
  return x;
}
#endif

#if defined(__x86_64__)
// classify()'s pass 1 on 16 pixels at a time with SSSE3/AVX2 byte shuffles (OpenCV's SSE2
// deinterleave of 3 channels is a long chain of unpacks): the same integer tests and outputs as
// the portable loop (candidate bit, (v << 8) | diff, the three planes). Returns the pixels done.
__attribute__((target("avx2"))) int candidates_avx2(int n, const std::uint8_t* px,
                                                    std::uint8_t* out, std::uint16_t* vd,
                                                    std::uint8_t* plane_r, std::uint8_t* plane_g,
                                                    std::uint8_t* plane_b, int s_floor,
                                                    int v_floor) {
  // Byte k of the result takes byte index[k] of the source (-1: zero); pixel i's channel c is
  // byte 3 i + c of the 48 loaded.
  auto pick = [](int channel, int part) {
    alignas(16) std::int8_t index[16];
    for (int i = 0; i < 16; ++i) {
      const int byte = 3 * i + channel - 16 * part;
      index[i] = static_cast<std::int8_t>(byte >= 0 && byte < 16 ? byte : -1);
    }
    return _mm_load_si128(reinterpret_cast<const __m128i*>(index));
  };
  __m128i shuffle[3][3];
  for (int c = 0; c < 3; ++c) {
    for (int part = 0; part < 3; ++part) shuffle[c][part] = pick(c, part);
  }
  const __m256i k255 = _mm256_set1_epi16(255);
  const __m256i s_floor16 = _mm256_set1_epi16(static_cast<short>(s_floor));
  const __m128i v_floor8 = _mm_set1_epi8(static_cast<char>(static_cast<std::uint8_t>(v_floor)));
  const __m128i one = _mm_set1_epi8(1);
  int x = 0;
  for (; x + 16 <= n; x += 16) {
    const std::uint8_t* p = px + 3 * x;
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16));
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 32));
    __m128i channel[3];
    for (int k = 0; k < 3; ++k) {
      channel[k] = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a, shuffle[k][0]),
                                             _mm_shuffle_epi8(b, shuffle[k][1])),
                                _mm_shuffle_epi8(c, shuffle[k][2]));
    }
    const __m128i r = channel[0], g = channel[1], bl = channel[2];
    const __m128i v = _mm_max_epu8(r, _mm_max_epu8(g, bl));
    const __m128i diff = _mm_sub_epi8(v, _mm_min_epu8(r, _mm_min_epu8(g, bl)));
    // diff · 255 >= s_floor · v in 16 bits (both below 65536), unsigned: max(a, b) == a.
    const __m256i d16 = _mm256_cvtepu8_epi16(diff);
    const __m256i v16 = _mm256_cvtepu8_epi16(v);
    const __m256i lhs = _mm256_mullo_epi16(d16, k255);
    const __m256i rhs = _mm256_mullo_epi16(v16, s_floor16);
    const __m256i saturated16 = _mm256_cmpeq_epi16(_mm256_max_epu16(lhs, rhs), lhs);
    const __m128i saturated = _mm_packs_epi16(_mm256_castsi256_si128(saturated16),
                                              _mm256_extracti128_si256(saturated16, 1));
    const __m128i bright = _mm_cmpeq_epi8(_mm_max_epu8(v, v_floor8), v);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x),
                     _mm_and_si128(_mm_and_si128(saturated, bright), one));
    // Little-endian u16 lanes of (diff, v) byte pairs: (v << 8) | diff.
    _mm_storeu_si128(reinterpret_cast<__m128i*>(vd + x), _mm_unpacklo_epi8(diff, v));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(vd + x + 8), _mm_unpackhi_epi8(diff, v));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(plane_r + x), r);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(plane_g + x), g);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(plane_b + x), bl);
  }
  return x;
}
#endif

}  // namespace

BlobDetector::BlobDetector(const CameraModel& model) : model_(model) {
  if (const auto problems = model.validate(); !problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p;
    throw std::invalid_argument("camera model: " + all);
  }
  const double step_phi = 2.0 * std::numbers::pi / model_.bearings;
  // Per column, prefix sums of a cell's area (real-image pixels², ρ Δρ Δφ) and of its radial
  // moment (area · ρ, pixels³): a run's share of a blob's sums is two differences.
  column_area_prefix_.assign(model_.radial_bins + 1, 0.0);
  column_moment_prefix_.assign(model_.radial_bins + 1, 0.0);
  for (int i = 0; i < model_.radial_bins; ++i) {
    const double radius = model_.column_radius(i);
    const double area = radius * model_.radial_step() * step_phi;
    column_area_prefix_[i + 1] = column_area_prefix_[i] + area;
    column_moment_prefix_[i + 1] = column_moment_prefix_[i] + area * radius;
  }
  row_cos_.resize(model_.bearings);
  row_sin_.resize(model_.bearings);
  for (int j = 0; j < model_.bearings; ++j) {
    row_cos_[j] = std::cos(model_.row_bearing(j));
    row_sin_[j] = std::sin(model_.row_bearing(j));
  }
  // OpenCV's RGB2HSV_b tables for the 0–180 hue range (imgproc color_hsv): cvRound of
  // (255 << 12) / v and (180 << 12) / (6 diff), s = diff·sdiv[v] and h = h6·hdiv[diff] rounded.
  std::array<int, 256> saturation_divisor{};
  for (int i = 1; i < 256; ++i) {
    saturation_divisor[i] = cvRound((255 << kHsvShift) / (1.0 * i));
    hue_divisor_[i] = cvRound((180 << kHsvShift) / (6.0 * i));
  }
  // Bit c of entry h: h lies in window c's saturation (value) range.
  std::array<std::uint8_t, 256> saturation_windows{};
  std::array<std::uint8_t, 256> value_windows{};
  any_saturation_min_ = 255;
  any_value_min_ = 255;
  for (int c = 0; c < kBlobColours; ++c) {
    const ColourWindow& w = model_.windows[c];
    any_saturation_min_ = std::min(any_saturation_min_, w.saturation_min);
    any_value_min_ = std::min(any_value_min_, w.value_min);
    const auto bit = static_cast<std::uint8_t>(1u << c);
    for (int h = 0; h < 256; ++h) {
      const bool in = w.hue_min <= w.hue_max ? h >= w.hue_min && h <= w.hue_max
                                             : h >= w.hue_min || h <= w.hue_max;
      if (in) hue_windows_[h] |= bit;
      if (h >= w.saturation_min && h <= w.saturation_max) saturation_windows[h] |= bit;
      if (h >= w.value_min && h <= w.value_max) value_windows[h] |= bit;
    }
  }
  // Saturation and value windows together, by (value, max − min): one look-up per pixel for
  // OpenCV's rounded saturation and both windows (64 KB).
  saturation_value_windows_.assign(256 * 256, 0);
  for (int v = 0; v < 256; ++v) {
    for (int diff = 0; diff <= v; ++diff) {
      const int sat = (diff * saturation_divisor[v] + kHsvHalf) >> kHsvShift;
      saturation_value_windows_[(v << 8) | diff] = saturation_windows[sat] & value_windows[v];
    }
  }
}

void BlobDetector::classify(const cv::Mat& image) {
  classes_.create(image.size(), CV_8U);
  unsigned present = 0;
  // Pass 1, branch-free so the compiler vectorises it: a superset of the pixels whose rounded
  // saturation can reach the lowest saturation_min. OpenCV's s = round(diff · round(255·4096/v)
  // / 4096) >= s_min implies diff · 255 >= (s_min − 0.54) v, hence the test with s_min − 1.
  const int s_floor = std::max(0, any_saturation_min_ - 1);
  const int v_floor = any_value_min_;
  // Continuous images (all rendered ones) are one long row.
  const bool flat = image.isContinuous() && classes_.isContinuous();
  const int rows = flat ? 1 : image.rows;
  const int cols = flat ? image.rows * image.cols : image.cols;
  // Pass 1 also keeps each pixel's (value, diff) pair, as the index (v << 8) | diff of the
  // (value, diff) table: pass 2 then needs no max and min of its own (the compiler turned them
  // into a branch, mispredicted on noisy magenta, whose brightest channel is red or blue).
  // It keeps the channels as planes too, for the AVX2 pass 2.
  [[maybe_unused]] const bool wide = core::simd::avx2();
  const std::size_t pixels = static_cast<std::size_t>(rows) * cols;
  value_diff_.resize(pixels);
  planes_.resize(3 * pixels);
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* __restrict px = image.ptr<std::uint8_t>(y);
    std::uint8_t* __restrict out = classes_.ptr<std::uint8_t>(y);
    const std::size_t row_start = static_cast<std::size_t>(y) * cols;
    std::uint16_t* __restrict vd = value_diff_.data() + row_start;
    std::uint8_t* __restrict plane_r = planes_.data() + row_start;
    std::uint8_t* __restrict plane_g = plane_r + pixels;
    std::uint8_t* __restrict plane_b = plane_g + pixels;
    int x = 0;
#if defined(__x86_64__)
    if (wide) {
      x = candidates_avx2(cols, px, out, vd, plane_r, plane_g, plane_b, s_floor, v_floor);
    }
#endif
#if CV_SIMD128
    // 16 pixels at a time with OpenCV's universal intrinsics (SSE2 on any x86-64).
    const cv::v_uint16x8 s_floor16 = cv::v_setall_u16(static_cast<std::uint16_t>(s_floor));
    const cv::v_uint16x8 k255 = cv::v_setall_u16(255);
    const cv::v_uint8x16 v_floor8 = cv::v_setall_u8(static_cast<std::uint8_t>(v_floor));
    const cv::v_uint8x16 one = cv::v_setall_u8(1);
    for (; x + 16 <= cols; x += 16) {
      cv::v_uint8x16 r, g, b;
      cv::v_load_deinterleave(px + 3 * x, r, g, b);
      const cv::v_uint8x16 v = cv::v_max(r, cv::v_max(g, b));
      const cv::v_uint8x16 diff = v - cv::v_min(r, cv::v_min(g, b));
      cv::v_uint16x8 d0, d1, v0, v1;
      cv::v_expand(diff, d0, d1);
      cv::v_expand(v, v0, v1);
      // diff · 255 and s_floor · v stay below 65536.
      const cv::v_uint8x16 saturated =
          cv::v_pack(cv::v_mul_wrap(d0, k255) >= cv::v_mul_wrap(v0, s_floor16),
                     cv::v_mul_wrap(d1, k255) >= cv::v_mul_wrap(v1, s_floor16));
      cv::v_store(out + x, saturated & (v >= v_floor8) & one);
      // Little-endian u16 lanes of (diff, v) byte pairs: (v << 8) | diff.
      cv::v_uint8x16 pair_lo, pair_hi;
      cv::v_zip(diff, v, pair_lo, pair_hi);
      cv::v_store(vd + x, cv::v_reinterpret_as_u16(pair_lo));
      cv::v_store(vd + x + 8, cv::v_reinterpret_as_u16(pair_hi));
      if (wide) {  // only the AVX2 pass 2 reads the planes
        cv::v_store(plane_r + x, r);
        cv::v_store(plane_g + x, g);
        cv::v_store(plane_b + x, b);
      }
    }
#endif
    for (; x < cols; ++x) {
      const int r = px[3 * x], g = px[3 * x + 1], b = px[3 * x + 2];
      const int v = std::max(r, std::max(g, b));
      const int diff = v - std::min(r, std::min(g, b));
      out[x] = static_cast<std::uint8_t>((diff * 255 >= s_floor * v) & (v >= v_floor));
      vd[x] = static_cast<std::uint16_t>((v << 8) | diff);
      plane_r[x] = static_cast<std::uint8_t>(r);
      plane_g[x] = static_cast<std::uint8_t>(g);
      plane_b[x] = static_cast<std::uint8_t>(b);
    }
  }
  // Pass 2: OpenCV's exact integer HSV and every window. On the AVX2 path for every pixel of a
  // row (8 at a time), then as on the portable path for the rest of the row: on its candidates
  // only, gathered into a list first (branch-free), then classified without a branch:
  // a noisy magenta pixel's brightest channel is red or blue at random, and candidates lie
  // scattered along blob edges, so branching per pixel was mispredicted.
  const std::uint8_t* hue_windows = hue_windows_.data();
  const std::uint8_t* saturation_value_windows = saturation_value_windows_.data();
  const int* hue_divisor = hue_divisor_.data();
  candidates_.resize(static_cast<std::size_t>(cols) + 1);
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* __restrict px = image.ptr<std::uint8_t>(y);
    std::uint8_t* __restrict out = classes_.ptr<std::uint8_t>(y);
    const std::size_t row_start = static_cast<std::size_t>(y) * cols;
    const std::uint16_t* __restrict vd = value_diff_.data() + row_start;
    int done = 0;
#if defined(__x86_64__)
    if (wide) {
      done = exact_windows_avx2(cols, planes_.data() + row_start, planes_.data() + pixels + row_start,
                                planes_.data() + 2 * pixels + row_start, vd, out,
                                hue_windows, saturation_value_windows, &present);
    }
#endif
    int* __restrict list = candidates_.data();
    int n = 0;
    for (int x = done; x < cols; ++x) {
      list[n] = x;
      n += out[x];
    }
    for (int k = 0; k < n; ++k) {
      const int x = list[k];
      const int r = px[3 * x], g = px[3 * x + 1], b = px[3 * x + 2];
      const int value_and_diff = vd[x];
      const int v = value_and_diff >> 8;
      const int diff = value_and_diff & 0xff;
      // OpenCV's integer hue: sector offset 0 (max red), 2 diff (green), 4 diff (blue), chosen
      // with masks as OpenCV does.
      const int is_red = -static_cast<int>(v == r);
      const int is_green = -static_cast<int>(v == g) & ~is_red;
      const int is_blue = ~(is_red | is_green);
      int hue = (is_red & (g - b)) | (is_green & (b - r + 2 * diff)) | (is_blue & (r - g + 4 * diff));
      hue = (hue * hue_divisor[diff] + kHsvHalf) >> kHsvShift;
      hue += 180 & -static_cast<int>(hue < 0);
      // Window membership as the AND of the hue table and the (value, diff) table: exact and
      // branch-free.
      const std::uint8_t bits = hue_windows[hue] & saturation_value_windows[value_and_diff];
      present |= bits;
      out[x] = bits;
    }
  }
  present_ = static_cast<std::uint8_t>(present);
}

void BlobDetector::extract_mask(int colour, cv::Mat& mask) const {
  mask.create(classes_.size(), CV_8U);
  const std::uint8_t bit = static_cast<std::uint8_t>(1u << colour);
  const bool flat = classes_.isContinuous() && mask.isContinuous();
  const int rows = flat ? 1 : classes_.rows;
  const int cols = flat ? classes_.rows * classes_.cols : classes_.cols;
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* __restrict in = classes_.ptr<std::uint8_t>(y);
    std::uint8_t* __restrict out = mask.ptr<std::uint8_t>(y);
    int x = 0;
#if CV_SIMD128
    const cv::v_uint8x16 bits = cv::v_setall_u8(bit);
    const cv::v_uint8x16 zero = cv::v_setzero_u8();
    for (; x + 16 <= cols; x += 16) {
      cv::v_store(out + x, (cv::v_load(in + x) & bits) != zero);  // 0xFF where set
    }
#endif
    for (; x < cols; ++x) out[x] = (in[x] & bit) ? 255 : 0;
  }
}

void BlobDetector::colour_mask(const cv::Mat& image, BlobColour c, cv::Mat& mask) {
  if (image.type() != CV_8UC3) {
    throw std::invalid_argument("BlobDetector::colour_mask: expected an 8-bit 3-channel image");
  }
  classify(image);
  extract_mask(static_cast<int>(c), mask);
}

int BlobDetector::find(std::vector<int>& parent, int label) {
  while (parent[label] != label) {
    parent[label] = parent[parent[label]];
    label = parent[label];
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
    throw std::invalid_argument("BlobDetector::detect: expected a " + std::to_string(rows) + " x " +
                                std::to_string(cols) +
                                " (bearings x radial bins) 8-bit 3-channel image");
  }
  classify(polar);
  for (int c = 0; c < kBlobColours; ++c) {
    if ((present_ >> c) & 1u) label_colour(c, blobs);  // else the common case: nothing to label
  }
}

void BlobDetector::label_colour(int c, std::vector<Blob>& blobs) {
  const ColourWindow& w = model_.windows[c];
  const int rows = model_.bearings;
  const int cols = model_.radial_bins;
  const auto bit = static_cast<std::uint8_t>(1u << c);
  row_first_.resize(static_cast<std::size_t>(rows) + 1);
  // Runs of the colour's pixels, row by row. First the whole image as one bit mask (bit p =
  // pixel p of the continuous class image, 16 pixels per SSE2 compare), then each row's bits
  // read out of it a word at a time and its runs found by bit arithmetic: a run starts at a set
  // bit whose lower neighbour is clear and ends after a set bit whose upper neighbour is clear
  // (a branch per pixel was mispredicted along blob edges).
  const std::size_t pixels = static_cast<std::size_t>(rows) * cols;
  // One word of padding: a row's read may look one word past its last bit.
  image_bits_.assign(pixels / 64 + 2, 0);
  std::uint64_t* const image_bits = image_bits_.data();
  {
    const std::uint8_t* cls = classes_.ptr<std::uint8_t>(0);  // classes_ is continuous
    std::size_t p = 0;
#if defined(__SSE2__)
    const __m128i b16 = _mm_set1_epi8(static_cast<char>(bit));
    for (; p + 16 <= pixels; p += 16) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cls + p));
      const auto lanes = static_cast<std::uint64_t>(static_cast<std::uint32_t>(
          _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_and_si128(x, b16), b16))));
      image_bits[p >> 6] |= lanes << (p & 63);
    }
#endif
    for (; p < pixels; ++p) {
      image_bits[p >> 6] |= static_cast<std::uint64_t>((cls[p] & bit) != 0) << (p & 63);
    }
  }
  // Bits [first, first + 64) of the image mask.
  auto bits_from = [image_bits](std::size_t first) {
    const std::size_t word = first >> 6;
    const unsigned shift = first & 63;
    const std::uint64_t low = image_bits[word] >> shift;
    return shift == 0 ? low : low | (image_bits[word + 1] << (64 - shift));
  };
  const int words = (cols + 63) / 64;
  // At most a run per two pixels of a row, rounded up; sized once (only the first n_runs used).
  if (runs_.size() < pixels / 2 + rows) runs_.resize(pixels / 2 + rows);
  Run* const run_out = runs_.data();
  int n_runs = 0;
  for (int j = 0; j < rows; ++j) {
    row_first_[j] = n_runs;
    const std::size_t row_start = static_cast<std::size_t>(j) * cols;
    if (words == 1) {
      const std::uint64_t x = bits_from(row_start) & (~std::uint64_t{0} >> (64 - cols));
      std::uint64_t starts = x & ~(x << 1);
      std::uint64_t lasts = x & ~(x >> 1);
      while (starts != 0) {
        run_out[n_runs++] = {j, std::countr_zero(starts), std::countr_zero(lasts) + 1};
        starts &= starts - 1;
        lasts &= lasts - 1;
      }
      continue;
    }
    // Wider rows: the row's words, then the runs by counting zeros across them.
    row_mask_.resize(static_cast<std::size_t>(words));
    std::uint64_t* mask = row_mask_.data();
    std::uint64_t any = 0;
    for (int wi = 0; wi < words; ++wi) {
      const int left = cols - 64 * wi;
      mask[wi] = bits_from(row_start + 64 * static_cast<std::size_t>(wi)) &
                 (left >= 64 ? ~std::uint64_t{0} : ~std::uint64_t{0} >> (64 - left));
      any |= mask[wi];
    }
    if (any == 0) continue;
    auto next = [&](int i, bool set) {  // first column >= i whose bit is `set`, else cols
      while (i < cols) {
        const std::uint64_t word = set ? mask[i >> 6] : ~mask[i >> 6];
        const std::uint64_t x = word >> (i & 63);
        if (x != 0) return std::min(cols, i + std::countr_zero(x));
        i = (i | 63) + 1;
      }
      return cols;
    };
    for (int i = next(0, true); i < cols;) {
      const int end = next(i, false);
      run_out[n_runs++] = {j, i, end};
      i = next(end, true);
    }
  }
  row_first_[rows] = n_runs;

  // Runs of neighbouring rows touch when their column ranges overlap (4 neighbours) or overlap
  // or meet at a corner (8 neighbours). Joining always keeps the lower index as the root, so a
  // component's root is its first run in raster order.
  const int slack = model_.connectivity == 8 ? 1 : 0;
  auto join_rows = [&](std::vector<int>& parent, const int* id, int row_a, int row_b) {
    int p = row_first_[row_a];
    int q = row_first_[row_b];
    const int p_end = row_first_[row_a + 1];
    const int q_end = row_first_[row_b + 1];
    while (p < p_end && q < q_end) {
      const Run& a = runs_[p];
      const Run& b = runs_[q];
      if (a.begin < b.end + slack && b.begin < a.end + slack) {
        const int ra = find(parent, id ? id[p] : p);
        const int rb = find(parent, id ? id[q] : q);
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
      // The run that ends first cannot touch the other row's next run.
      if (a.end < b.end) {
        ++p;
      } else {
        ++q;
      }
    }
  };
  run_parent_.resize(n_runs);
  for (int k = 0; k < n_runs; ++k) run_parent_[k] = k;
  for (int j = 1; j < rows; ++j) join_rows(run_parent_, nullptr, j - 1, j);

  // Components numbered by their first pixel in raster order; each one's area and moments
  // summed run by run in raster order (a run's share from prefix sums over the columns).
  component_.resize(n_runs);
  int n = 0;
  for (int k = 0; k < n_runs; ++k) {
    const int root = find(run_parent_, k);
    component_[k] = root == k ? n++ : component_[root];
  }
  // The sums of the current component stay in registers while its runs follow one another
  // (each component's terms are still added in raster order, so the bits are those of adding
  // in memory run by run, without a store-to-load wait per run).
  sums_.assign(static_cast<std::size_t>(n) * 3, 0.0);
  int current = 0;  // the first run's component
  double area = 0.0, sum_x = 0.0, sum_y = 0.0;
  for (int k = 0; k < n_runs; ++k) {
    const Run& run = runs_[k];
    if (component_[k] != current) {
      double* s = &sums_[static_cast<std::size_t>(current) * 3];
      s[0] = area;
      s[1] = sum_x;
      s[2] = sum_y;
      current = component_[k];
      const double* next = &sums_[static_cast<std::size_t>(current) * 3];
      area = next[0];
      sum_x = next[1];
      sum_y = next[2];
    }
    const double moment = column_moment_prefix_[run.end] - column_moment_prefix_[run.begin];
    area += column_area_prefix_[run.end] - column_area_prefix_[run.begin];
    sum_x += moment * row_cos_[run.row];
    sum_y += moment * row_sin_[run.row];
  }
  if (n_runs > 0) {
    double* s = &sums_[static_cast<std::size_t>(current) * 3];
    s[0] = area;
    s[1] = sum_x;
    s[2] = sum_y;
  }

  // The seam: row 0 (bearing 0) and row rows−1 (bearing −Δφ) are neighbours. Components it
  // joins are merged into the first one, in component order.
  parent_.resize(n);
  for (int k = 0; k < n; ++k) parent_[k] = k;
  if (rows > 2) join_rows(parent_, component_.data(), rows - 1, 0);
  for (int k = 0; k < n; ++k) {
    const int root = find(parent_, k);
    if (root == k) continue;
    for (int m = 0; m < 3; ++m) sums_[root * 3 + m] += sums_[k * 3 + m];
  }
  for (int k = 0; k < n; ++k) {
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

void colour_mask_opencv(const cv::Mat& image, const ColourWindow& w, cv::Mat& mask) {
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_RGB2HSV);
  if (w.hue_min <= w.hue_max) {
    cv::inRange(hsv, cv::Scalar(w.hue_min, w.saturation_min, w.value_min),
                cv::Scalar(w.hue_max, w.saturation_max, w.value_max), mask);
  } else {  // wraps through hue 0
    cv::Mat low;
    cv::inRange(hsv, cv::Scalar(w.hue_min, w.saturation_min, w.value_min),
                cv::Scalar(255, w.saturation_max, w.value_max), mask);
    cv::inRange(hsv, cv::Scalar(0, w.saturation_min, w.value_min),
                cv::Scalar(w.hue_max, w.saturation_max, w.value_max), low);
    cv::bitwise_or(mask, low, mask);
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
