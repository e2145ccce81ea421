#pragma once
// Pictures and videos through the media plug-in (apps/media_plugin.cpp), loaded on first use.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/atomic_file.h"

namespace habanero::app {

/// PNG bytes of an 8-bit (1 or 3 channel) or 16-bit grey image, with `comment` (if not empty) as
/// a tEXt chunk "Comment" (what made the picture: `exiftool` and `identify -verbose` show it).
/// Throws UsageError naming the plug-in when it cannot be loaded.
std::vector<unsigned char> encode_png(const cv::Mat& image, const std::string& comment = "");

/// An MP4 writer (codec mp4v) whose file is written under a temporary name and renamed by
/// finish(), so an interrupted run leaves none.
class VideoSink {
 public:
  VideoSink(const std::string& path, cv::Size size, double fps);
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;
  ~VideoSink();
  void add(const cv::Mat& frame);
  void finish();

 private:
  std::string path_, target_, tmp_;
  std::unique_ptr<core::LiveTemporary> live_;
  void* writer_ = nullptr;
  bool finished_ = false;
};

}  // namespace habanero::app
