// The media plug-in: PNG encoding and MP4 writing with OpenCV's imgcodecs and videoio, built as
// a module that the command line loads only when a run writes a picture or a video. Those two
// OpenCV modules pull in about 230 shared libraries (GDAL, FFmpeg, ...) whose dynamic linking
// took 0.2 s at every start of the program, and irace starts one program per evaluation.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

extern "C" {

bool habanero_media_encode_png(const cv::Mat* image, std::vector<unsigned char>* out) {
  return cv::imencode(".png", *image, *out);
}

// `codec`: a four-character code, "avc1" (H.264) or "mp4v" (MPEG-4 Part 2); null when this
// OpenCV build cannot write it.
void* habanero_media_video_open(const char* path, int width, int height, double fps,
                                const char* codec) {
  auto* w = new cv::VideoWriter(path, cv::CAP_FFMPEG,
                                cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]),
                                fps, cv::Size(width, height));
  if (!w->isOpened()) {
    delete w;
    return nullptr;
  }
  return w;
}

void habanero_media_video_write(void* writer, const cv::Mat* frame) {
  static_cast<cv::VideoWriter*>(writer)->write(*frame);
}

void habanero_media_video_close(void* writer) { delete static_cast<cv::VideoWriter*>(writer); }

}  // extern "C"
