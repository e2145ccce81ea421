// A `simulate` run's pictures and videos (apps/physics_plugin.h RunPictures), in the physics
// plug-in: the top-down video and snapshot, the floor's coloured fraction, a robot's camera
// images.
#include "apps/run_pictures.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "apps/media.h"
#include "apps/progress.h"
#include "apps/render.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "sim/physics_sim.h"

namespace habanero::app {

std::vector<unsigned char> floor_png(const world::World& world, double t,
                                     const std::string& comment) {
  const auto* field = world.floor_field();
  if (!field) throw core::UsageError("--floor-out: the run has no photochromic floor");
  int c0 = 0, r0 = 0, c1 = field->columns() - 1, r1 = field->rows() - 1;
  if (static_cast<long>(field->columns()) * field->rows() > 16'000'000L) {
    c0 = field->columns();
    r0 = field->rows();
    c1 = r1 = -1;
    field->for_each_touched([&](photochromic::CellIndex c) {
      c0 = std::min(c0, c.ix);
      c1 = std::max(c1, c.ix);
      r0 = std::min(r0, c.iy);
      r1 = std::max(r1, c.iy);
    });
    if (c1 < 0) c0 = r0 = c1 = r1 = 0;  // nothing lit: one white pixel
    c0 = std::max(0, c0 - 8);
    r0 = std::max(0, r0 - 8);
    c1 = std::min(field->columns() - 1, c1 + 8);
    r1 = std::min(field->rows() - 1, r1 + 8);
  }
  cv::Mat image(r1 - r0 + 1, c1 - c0 + 1, CV_16UC1, cv::Scalar(0));
  field->for_each_touched([&](photochromic::CellIndex c) {
    if (c.ix < c0 || c.ix > c1 || c.iy < r0 || c.iy > r1) return;
    const double x = field->coloured_fraction(c, t);
    image.at<std::uint16_t>(r1 - c.iy, c.ix - c0) =
        static_cast<std::uint16_t>(std::lround(std::clamp(x, 0.0, 1.0) * 65535.0));
  });
  return encode_png(image, comment);
}

namespace {

void write_bytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  core::AtomicFile f(path);
  f.stream().write(reinterpret_cast<const char*>(bytes.data()),
                   static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

void put_bytes(core::AtomicFile& f, const std::vector<unsigned char>& bytes) {
  f.stream().write(reinterpret_cast<const char*>(bytes.data()),
                   static_cast<std::streamsize>(bytes.size()));
}

class Pictures final : public RunPictures {
 public:
  Pictures(const PictureRequest& r, automode::SwarmSimulation& sim)
      : r_(r), physics_(dynamic_cast<automode::PhysicsSimulation*>(&sim)) {
    if (!r.camera_dump.empty() && !physics_) {
      throw core::UsageError("--camera-dump: only the physics profile renders images");
    }
    if (!r.floor_out.empty() && !physics_) {
      throw core::UsageError("--floor-out: only the physics profile has a photochromic floor");
    }
    require_media_plugin();  // the pictures are encoded at the end: fail before the run
    if (!r.snapshot.empty()) snapshot_file_ = std::make_unique<core::AtomicFile>(r.snapshot);
    if (!r.floor_out.empty()) floor_file_ = std::make_unique<core::AtomicFile>(r.floor_out);
    if (!r.video.empty() || !r.snapshot.empty()) {
      renderer_ = std::make_unique<TopDownRenderer>(sim.arena(), 400.0, r.caption);
    }
    if (!r.video.empty()) {
      video_ = std::make_unique<VideoSink>(r.video, renderer_->size(), 30.0, r.provenance);
    }
  }

  void step(const automode::SwarmSimulation& sim, const std::vector<int>& states,
            long step) override {
    // The video's ETA is timed from the run's first step, not from the set-up above (which
    // loads the media plug-in and opens the video).
    if (steps_ == 0) started_ = std::chrono::steady_clock::now();
    steps_ = step;
    if (video_) {
      renderer_->draw(sim, states, frame_);
      video_->add(frame_);
      if (r_.progress && step % 10 == 0 && step < r_.steps) {
        progress_.show_steps("simulate: video", step, r_.steps, started_);
      }
    }
    if (!r_.camera_dump.empty() && step % r_.camera_every == 0) {
      physics_->swarm().render_camera(r_.camera_robot, camera_image_);
      const auto png = encode_png(camera_image_, r_.provenance);
      char name[64];
      std::snprintf(name, sizeof name, "robot%d-step%06ld.png", r_.camera_robot, step);
      write_bytes((std::filesystem::path(r_.camera_dump) / name).string(), png);
    }
  }

  void finish(const automode::SwarmSimulation& sim, const std::vector<int>& states) override {
    // Everything is produced before anything is renamed into place.
    if (snapshot_file_) {
      renderer_->draw(sim, states, frame_);
      put_bytes(*snapshot_file_, encode_png(frame_, r_.provenance));
    }
    if (floor_file_) {
      put_bytes(*floor_file_,
                floor_png(physics_->swarm().world(), physics_->time(), r_.provenance));
    }
    if (snapshot_file_) snapshot_file_->commit();
    if (floor_file_) floor_file_->commit();
    if (video_) {
      if (r_.progress) progress_.show_steps("simulate: video", steps_, r_.steps, started_);
      video_->finish();
    }
    // A camera dump's folder says what made its images.
    if (!r_.camera_dump.empty()) {
      core::AtomicFile f((std::filesystem::path(r_.camera_dump) / "provenance.txt").string());
      f.stream() << r_.provenance;
      f.commit();
    }
  }

 private:
  PictureRequest r_;
  automode::PhysicsSimulation* physics_;
  std::unique_ptr<core::AtomicFile> snapshot_file_, floor_file_;
  std::unique_ptr<TopDownRenderer> renderer_;
  std::unique_ptr<VideoSink> video_;
  cv::Mat frame_, camera_image_;
  ProgressLine progress_;
  std::chrono::steady_clock::time_point started_;  // at the first step()
  long steps_ = 0;
};

}  // namespace

std::unique_ptr<RunPictures> make_run_pictures(const PictureRequest& request,
                                               automode::SwarmSimulation& sim) {
  return std::make_unique<Pictures>(request, sim);
}

}  // namespace habanero::app
