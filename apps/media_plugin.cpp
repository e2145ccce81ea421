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

void* habanero_media_video_open(const char* path, int width, int height, double fps) {
  auto* w = new cv::VideoWriter(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                                cv::Size(width, height));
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
