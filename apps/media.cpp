#include "apps/media.h"

#include <zlib.h>

#include <cstdint>

#include <dlfcn.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>

#include "core/atomic_file.h"
#include "core/error.h"

namespace habanero::app {

namespace {

struct Plugin {
  bool (*encode_png)(const cv::Mat*, std::vector<unsigned char>*) = nullptr;
  void* (*video_open)(const char*, int, int, double) = nullptr;
  void (*video_write)(void*, const cv::Mat*) = nullptr;
  void (*video_close)(void*) = nullptr;
};

// The plug-in sits beside the executable (the build tree's apps/); HABANERO_MEDIA_PLUGIN, the
// path CMake built it at, is the fallback for programs elsewhere (tests, benchmarks).
const Plugin& plugin() {
  static std::once_flag once;
  static Plugin p;
  static std::string error;
  std::call_once(once, [] {
    std::vector<std::string> candidates;
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back((exe.parent_path() / "libhabanero_media.so").string());
    candidates.push_back(HABANERO_MEDIA_PLUGIN);
    void* handle = nullptr;
    for (const auto& c : candidates) {
      handle = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle) break;
      const char* e = dlerror();
      error += "\n  " + c + ": " + (e ? e : "not loadable");
    }
    if (!handle) return;
    p.encode_png = reinterpret_cast<decltype(p.encode_png)>(dlsym(handle, "habanero_media_encode_png"));
    p.video_open = reinterpret_cast<decltype(p.video_open)>(dlsym(handle, "habanero_media_video_open"));
    p.video_write =
        reinterpret_cast<decltype(p.video_write)>(dlsym(handle, "habanero_media_video_write"));
    p.video_close =
        reinterpret_cast<decltype(p.video_close)>(dlsym(handle, "habanero_media_video_close"));
  });
  if (!p.encode_png || !p.video_open || !p.video_write || !p.video_close) {
    throw core::UsageError("cannot load the media plug-in (pictures, videos):" + error);
  }
  return p;
}

}  // namespace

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

VideoSink::VideoSink(const std::string& path, cv::Size size, double fps) : path_(path) {
  // Through a symbolic link to the file it names (core/atomic_file.h); never onto a device.
  const auto problem = core::output_file_problem(path);
  if (!problem.empty()) throw core::UsageError("--video: " + problem);
  target_ = core::output_target(path).string();
  std::error_code ec;
  if (std::filesystem::exists(target_, ec) && !std::filesystem::is_regular_file(target_, ec)) {
    throw core::UsageError("--video: '" + path + "' is not a regular file: an MP4 is written "
                           "to a file, not to a device or FIFO");
  }
  tmp_ = target_ + ".tmp-" + std::to_string(::getpid()) + ".mp4";
  live_ = std::make_unique<core::LiveTemporary>(tmp_);
  writer_ = plugin().video_open(tmp_.c_str(), size.width, size.height, fps);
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
  std::error_code ec;
  std::filesystem::rename(tmp_, target_, ec);
  if (ec) throw core::UsageError("--video: cannot write '" + path_ + "': " + ec.message());
  finished_ = true;
}

}  // namespace habanero::app
