#pragma once
// Pictures and videos through the media plug-in (apps/media_plugin.cpp), loaded on first use.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/atomic_file.h"

namespace habanero::app {

/// Loads the media plug-in now (it is otherwise loaded at the first picture), so that a run whose
/// pictures come at its end fails before it when the plug-in cannot be loaded.
void require_media_plugin();

/// PNG bytes of an 8-bit (1 or 3 channel) or 16-bit grey image, with `comment` (if not empty) as
/// a tEXt chunk "Comment" (what made the picture: `exiftool` and `identify -verbose` show it).
/// Throws UsageError naming the plug-in when it cannot be loaded.
std::vector<unsigned char> encode_png(const cv::Mat& image, const std::string& comment = "");

/// `mp4` (the bytes of an MP4 file) with `comment` as a QuickTime user-data comment: a box
/// "\xA9cmt" in a "udta" box at the end of "moov" (ffprobe shows it as the tag `comment`,
/// exiftool as Comment). Only when "moov" is the file's last top-level box, as FFmpeg's MP4
/// muxer writes it, since moving the boxes after it would break the sample offsets; returns
/// false, leaving `mp4` unchanged, otherwise or when the file is not a well-formed MP4.
/// A comment longer than 65,535 bytes is cut there (the box's 16-bit length).
bool add_mp4_comment(std::vector<unsigned char>& mp4, const std::string& comment);

/// An MP4 writer, H.264 where the OpenCV build has an encoder (else MPEG-4 Part 2, with a
/// warning; the environment variable HABANERO_VIDEO_CODEC=XXXX asks for another four-character
/// code), whose file is written under a temporary name and renamed by finish(), so an
/// interrupted run leaves none. The file carries `comment` (add_mp4_comment).
class VideoSink {
 public:
  VideoSink(const std::string& path, cv::Size size, double fps, std::string comment = "");
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;
  ~VideoSink();
  void add(const cv::Mat& frame);
  void finish();
  /// The four-character code written: "avc1" (H.264) or "mp4v".
  const std::string& codec() const { return codec_; }

 private:
  std::string path_, target_, tmp_, comment_, codec_;
  std::unique_ptr<core::LiveTemporary> live_;
  void* writer_ = nullptr;
  bool finished_ = false;
};

}  // namespace habanero::app
