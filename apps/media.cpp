#include "apps/media.h"

#include <dlfcn.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <mutex>

#include "apps/plugin.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace habanero::app {

namespace {

struct Plugin {
  bool (*encode_png)(const cv::Mat*, std::vector<unsigned char>*) = nullptr;
  void* (*video_open)(const char*, int, int, double, const char*) = nullptr;
  void (*video_write)(void*, const cv::Mat*) = nullptr;
  void (*video_close)(void*) = nullptr;
};

// HABANERO_MEDIA_PLUGIN: the path CMake built the plug-in at (apps/plugin.h).
const Plugin& plugin() {
  static std::once_flag once;
  static Plugin p;
  static std::string error;
  std::call_once(once, [] {
    void* handle =
        open_plugin("libhabanero_media.so", HABANERO_MEDIA_PLUGIN, RTLD_NOW | RTLD_LOCAL, error);
    if (!handle) return;
    bind_plugin_function(handle, "habanero_media_encode_png", p.encode_png, error);
    bind_plugin_function(handle, "habanero_media_video_open", p.video_open, error);
    bind_plugin_function(handle, "habanero_media_video_write", p.video_write, error);
    bind_plugin_function(handle, "habanero_media_video_close", p.video_close, error);
  });
  if (!p.encode_png || !p.video_open || !p.video_write || !p.video_close) {
    throw core::UsageError("cannot load the media plug-in (pictures, videos):" + error);
  }
  return p;
}

}  // namespace

void require_media_plugin() { plugin(); }

std::vector<unsigned char> encode_png(const cv::Mat& image, const std::string& comment) {
  std::vector<unsigned char> out;
  if (!plugin().encode_png(&image, &out)) throw core::UsageError("PNG encoding failed");
  // A PNG is an 8-byte signature, then chunks (length, type, data, CRC-32 of type and data);
  // the first is IHDR (13 bytes of data). The tEXt chunk goes right after it: keyword, NUL,
  // Latin-1 text.
  constexpr std::size_t kAfterIhdr = 8 + 4 + 4 + 13 + 4;
  if (comment.empty() || out.size() < kAfterIhdr) return out;
  std::vector<unsigned char> chunk = {'t', 'E', 'X', 't'};
  for (char c : std::string("Comment")) chunk.push_back(static_cast<unsigned char>(c));
  chunk.push_back(0);
  for (char c : comment) chunk.push_back(static_cast<unsigned char>(c));
  const auto crc = static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), chunk.data(), static_cast<uInt>(chunk.size())));
  std::vector<unsigned char> bytes;
  const auto big_endian = [&](std::uint32_t v) {
    for (int k = 3; k >= 0; --k) bytes.push_back(static_cast<unsigned char>(v >> (8 * k)));
  };
  big_endian(static_cast<std::uint32_t>(chunk.size() - 4));
  bytes.insert(bytes.end(), chunk.begin(), chunk.end());
  big_endian(crc);
  out.insert(out.begin() + static_cast<std::ptrdiff_t>(kAfterIhdr), bytes.begin(), bytes.end());
  return out;
}

bool add_mp4_comment(std::vector<unsigned char>& mp4, const std::string& comment) {
  // ISO/IEC 14496-12 boxes: a 32-bit big-endian size (1: a 64-bit size follows the type; 0: to
  // the end of the file), a four-character type, the content.
  const auto be32 = [&](std::size_t at) {
    return (std::uint32_t{mp4[at]} << 24) | (std::uint32_t{mp4[at + 1]} << 16) |
           (std::uint32_t{mp4[at + 2]} << 8) | std::uint32_t{mp4[at + 3]};
  };
  std::size_t at = 0, moov = 0, moov_header = 0;
  bool found = false, last = false;
  while (at + 8 <= mp4.size()) {
    std::uint64_t size = be32(at);
    std::size_t header = 8;
    if (size == 1) {
      if (at + 16 > mp4.size()) return false;
      size = (std::uint64_t{be32(at + 8)} << 32) | be32(at + 12);
      header = 16;
    } else if (size == 0) {
      size = mp4.size() - at;
    }
    if (size < header || size > mp4.size() - at) return false;
    const bool is_moov = std::equal(mp4.begin() + static_cast<std::ptrdiff_t>(at + 4),
                                    mp4.begin() + static_cast<std::ptrdiff_t>(at + 8), "moov");
    if (is_moov) {
      found = true;
      moov = at;
      moov_header = header;
    }
    at += static_cast<std::size_t>(size);
    last = is_moov && at == mp4.size();
  }
  if (!found || !last || at != mp4.size()) return false;
  const std::string text = comment.substr(0, 0xFFFF);
  std::vector<unsigned char> udta;
  const auto put32 = [&](std::uint32_t v) {
    for (int k = 3; k >= 0; --k) udta.push_back(static_cast<unsigned char>(v >> (8 * k)));
  };
  const auto cmt_size = static_cast<std::uint32_t>(8 + 4 + text.size());
  put32(8 + cmt_size);
  for (char c : std::string("udta")) udta.push_back(static_cast<unsigned char>(c));
  put32(cmt_size);
  udta.push_back(0xA9);
  for (char c : std::string("cmt")) udta.push_back(static_cast<unsigned char>(c));
  // QuickTime's international text: a 16-bit length, a 16-bit language code (0: unspecified).
  udta.push_back(static_cast<unsigned char>(text.size() >> 8));
  udta.push_back(static_cast<unsigned char>(text.size() & 0xFF));
  udta.push_back(0);
  udta.push_back(0);
  udta.insert(udta.end(), text.begin(), text.end());
  const std::uint64_t new_size = mp4.size() - moov + udta.size();
  if (moov_header == 8) {
    if (new_size > 0xFFFFFFFFu) return false;
    for (int k = 0; k < 4; ++k) {
      mp4[moov + static_cast<std::size_t>(k)] =
          static_cast<unsigned char>(new_size >> (8 * (3 - k)));
    }
  } else {
    for (int k = 0; k < 8; ++k) {
      mp4[moov + 8 + static_cast<std::size_t>(k)] =
          static_cast<unsigned char>(new_size >> (8 * (7 - k)));
    }
  }
  mp4.insert(mp4.end(), udta.begin(), udta.end());
  return true;
}

VideoSink::VideoSink(const std::string& path, cv::Size size, double fps, std::string comment)
    : path_(path), comment_(std::move(comment)) {
  // Through a symbolic link to the file it names (core/atomic_file.h); never onto a device.
  const auto problem = core::output_file_problem(path);
  if (!problem.empty()) throw core::UsageError("--video: " + problem);
  target_ = core::output_target(path).string();
  std::error_code ec;
  if (std::filesystem::exists(target_, ec) && !std::filesystem::is_regular_file(target_, ec)) {
    throw core::UsageError("--video: '" + path +
                           "' is not a regular file: an MP4 is written "
                           "to a file, not to a device or FIFO");
  }
  tmp_ = target_ + ".tmp-" + std::to_string(::getpid()) + ".mp4";
  live_ = std::make_unique<core::LiveTemporary>(tmp_);
  // H.264 plays in browsers and slides; MPEG-4 Part 2 where this OpenCV build has no H.264
  // encoder. HABANERO_VIDEO_CODEC chooses another four-character code (docs/pictures.md).
  const char* asked = std::getenv("HABANERO_VIDEO_CODEC");
  codec_ = asked != nullptr && std::strlen(asked) == 4 ? asked : "avc1";
  writer_ = plugin().video_open(tmp_.c_str(), size.width, size.height, fps, codec_.c_str());
  if (!writer_ && codec_ != "mp4v") {
    std::cerr << "habanero: warning: --video: this OpenCV build cannot encode '" << codec_ << "'"
              << (codec_ == "avc1" ? " (H.264)" : "")
              << "; writing MPEG-4 Part 2 (mp4v), which some browsers do not play\n";
    codec_ = "mp4v";
    writer_ = plugin().video_open(tmp_.c_str(), size.width, size.height, fps, codec_.c_str());
  }
  if (!writer_) {
    throw core::UsageError("--video: cannot write '" + path +
                           "' (no MP4 writer in OpenCV here, or the folder is not writable)");
  }
}

VideoSink::~VideoSink() {
  if (writer_) plugin().video_close(writer_);
  if (!finished_) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void VideoSink::add(const cv::Mat& frame) { plugin().video_write(writer_, &frame); }

void VideoSink::finish() {
  plugin().video_close(writer_);
  writer_ = nullptr;
  if (!comment_.empty()) {
    std::vector<unsigned char> bytes;
    {
      std::ifstream in(tmp_, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    // A layout the comment cannot be added to keeps its video, without the comment.
    if (add_mp4_comment(bytes, comment_)) {
      std::ofstream out(tmp_, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(bytes.data()),
                static_cast<std::streamsize>(bytes.size()));
      if (!out.flush()) throw core::UsageError("--video: cannot write '" + tmp_ + "'");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, target_, ec);
  if (ec) throw core::UsageError("--video: cannot write '" + path_ + "': " + ec.message());
  finished_ = true;
}

}  // namespace habanero::app
