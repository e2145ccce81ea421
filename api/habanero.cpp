// The library front end (include/habanero/habanero.h) over the application layer: the same
// model loading, run preparation and mission loop as the command line, so the library and
// `habanero simulate` give the same result for the same definition.
#include "habanero/habanero.h"

#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>

#include "apps/mission_run.h"
#include "apps/physics_linked.h"
#include "apps/threads.h"
#include "sim/model_set.h"
#include "automode/evopheromone.h"
#include "automode/fsm_string.h"
#include "sim/physics_sim.h"
#include "sim/run.h"

namespace habanero {

namespace {

// The library links the physics code in (an installed library has no plug-in beside a user's
// program): the runs it prepares use it, at load time, before any call.
const bool kLinkedPhysics = [] {
  app::use_physics_plugin(app::linked_physics_plugin());
  return true;
}();

// Every failure of the layers below reaches the caller as habanero::Error with its message.
template <typename F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
}

std::filesystem::path installed_models() {
  // <prefix>/lib/libhabanero.so -> <prefix>/share/habanero/models
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&installed_models), &info) == 0 || !info.dli_fname) {
    return {};
  }
  const auto lib = std::filesystem::weakly_canonical(info.dli_fname).parent_path();
  return lib.parent_path() / "share" / "habanero" / "models";
}

app::ModelSources sources_of(const Definition& d) {
  app::ModelSources s;
  s.models_dir = d.models_dir.empty() ? std::filesystem::path(default_models_dir())
                                      : std::filesystem::path(d.models_dir);
  s.mission = d.mission;
  s.profile = d.profile;
  s.robot_file = d.robot_file;
  s.physics_file = d.physics_file;
  s.material_file = d.material_file;
  s.overrides = d.overrides;
  return s;
}

app::RunSetup setup_of(const Definition& d) {
  app::RunSetup r;
  if (d.robots < 0) throw Error("robots = " + std::to_string(d.robots) + ": must be >= 0");
  if (d.duration < 0 || !std::isfinite(d.duration)) {
    throw Error("duration = " + std::to_string(d.duration) + ": must be >= 0 (0: the mission's)");
  }
  if (d.robots > 0) r.robots = d.robots;
  if (d.duration > 0) r.duration = d.duration;
  r.seed = d.seed;
  r.noise = d.noise;
  r.cameras = d.cameras;
  return r;
}

app::ControllerChoice controller_of(const std::string& text, const app::ModelSet& models) {
  app::ControllerChoice c;
  if (text == "random-walk") {
    c.kind = app::ControllerChoice::Kind::kRandomWalk;
  } else if (text.rfind("nn:", 0) == 0) {
    c.kind = app::ControllerChoice::Kind::kNetwork;
    c.network = automode::load_network(text.substr(3));
  } else if (text.rfind("wheels:", 0) == 0) {
    c.kind = app::ControllerChoice::Kind::kWheels;
    const auto v = core::parse_number_list(std::string_view(text).substr(7));
    if (!v || v->size() != 2) throw Error("controller '" + text + "': expected wheels:L,R (m/s)");
    const double l = (*v)[0], r = (*v)[1];
    const double lim = models.robot.command_limit;
    if (std::abs(l) > lim || std::abs(r) > lim) {
      throw Error("controller '" + text + "': wheel speeds must be within +-" +
                  std::to_string(lim) + " m/s (the robot model's command limit)");
    }
    c.left = l;
    c.right = r;
  } else {
    c.kind = app::ControllerChoice::Kind::kFsm;
    c.fsm = automode::parse_fsm(text);
  }
  return c;
}

Pose pose_of(const automode::RobotView& v) {
  return {v.position.x(), v.position.y(), v.z, v.yaw, v.pitch, v.roll};
}

MissionResult run_one(const app::ModelSet& models, const app::RunSetup& setup,
                      const app::ControllerChoice& choice, bool record) {
  auto run = app::prepare_run(models, setup, choice.needs_camera());
  MissionResult out;
  auto snapshot = [&](const automode::SwarmSimulation& sim) {
    std::vector<Pose> poses;
    poses.reserve(static_cast<std::size_t>(sim.robots()));
    for (int i = 0; i < sim.robots(); ++i) poses.push_back(pose_of(sim.view(i)));
    out.trajectory.push_back(std::move(poses));
  };
  if (record) snapshot(*run.sim);
  automode::StepObserver observer;
  if (record) observer = [&](const automode::SwarmSimulation& sim, const std::vector<int>&, double) {
      snapshot(sim);
    };
  const auto r = automode::run_mission(*run.sim, models.mission.objective, run.events,
                                       app::controller_factory(choice, models),
                                       setup.seed, run.steps, observer);
  out.score = r.score;
  out.cost = r.cost;
  out.steps = r.steps;
  // As `simulate --json` and `evaluate` count them.
  out.warnings = r.warnings + static_cast<int>(models.warnings.size() + run.warnings.size());
  out.health = r.health;
  return out;
}

Image image_of(const cv::Mat& m) {
  Image out;
  out.width = m.cols;
  out.height = m.rows;
  out.rgb.resize(static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(m.rows) * 3);
  for (int y = 0; y < m.rows; ++y) {
    std::copy_n(m.ptr<std::uint8_t>(y), static_cast<std::size_t>(m.cols) * 3,
                out.rgb.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(m.cols) * 3);
  }
  return out;
}

}  // namespace

struct Simulation::Impl {
  app::ModelSet models;
  app::PreparedRun run;
  std::vector<automode::Rm41Output> outputs;
  bool cameras = false;

  void check(int robot) const {
    if (robot < 0 || robot >= run.robots) {
      throw Error("robot " + std::to_string(robot) + ": not a robot of this simulation (0.." +
                  std::to_string(run.robots - 1) + ")");
    }
  }
};

Simulation::Simulation(const Definition& d) {
  guarded([&] {
    auto impl = std::make_unique<Impl>();
    impl->models = app::load_model_set(sources_of(d));
    impl->cameras = d.cameras;
    impl->run = app::prepare_run(impl->models, setup_of(d), d.cameras);
    impl->outputs.assign(static_cast<std::size_t>(impl->run.robots), {});
    impl_ = std::move(impl);
    return 0;
  });
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

int Simulation::robots() const { return impl_->run.robots; }
double Simulation::time() const { return impl_->run.sim->time(); }
double Simulation::control_step() const { return impl_->models.physics.control_step; }
long Simulation::steps() const { return impl_->run.steps; }
std::string Simulation::mission() const { return impl_->models.scenario.name; }
std::string Simulation::profile() const { return impl_->run.profile; }
std::string Simulation::model_hash() const { return impl_->models.hash; }

Sensors Simulation::sensors(int robot) const {
  impl_->check(robot);
  return guarded([&] {
    automode::Rm41Input in;
    impl_->run.sim->read(robot, in, impl_->cameras);
    Sensors s;
    s.proximity = in.proximity;
    s.proximity_angle = in.proximity_angle;
    s.ground = in.ground;
    if (impl_->cameras) {
      for (const auto& b : in.seen_blobs()) {
        s.blobs.push_back({static_cast<Colour>(static_cast<int>(b.colour)), b.angle, b.distance});
      }
    }
    return s;
  });
}

void Simulation::set_wheels(int robot, double left, double right) {
  impl_->check(robot);
  if (!std::isfinite(left) || !std::isfinite(right)) {
    throw Error("set_wheels: wheel speeds must be finite numbers");
  }
  const double lim = impl_->models.robot.command_limit;
  auto& o = impl_->outputs[static_cast<std::size_t>(robot)];
  o.left = std::clamp(left, -lim, lim);
  o.right = std::clamp(right, -lim, lim);
}

void Simulation::set_uv(int robot, int leds) {
  impl_->check(robot);
  if (leds != 0 && leds != 3 && leds != 9) {
    throw Error("set_uv: " + std::to_string(leds) + " LEDs: must be 0, 3 (thin) or 9 (thick)");
  }
  impl_->outputs[static_cast<std::size_t>(robot)].uv_leds = leds;
}

void Simulation::step() {
  guarded([&] {
    for (int i = 0; i < impl_->run.robots; ++i) {
      impl_->run.sim->write(i, impl_->outputs[static_cast<std::size_t>(i)]);
    }
    impl_->run.sim->step();
    return 0;
  });
}

Pose Simulation::pose(int robot) const {
  impl_->check(robot);
  return pose_of(impl_->run.sim->view(robot));
}

std::vector<Pose> Simulation::poses() const {
  std::vector<Pose> out;
  for (int i = 0; i < impl_->run.robots; ++i) out.push_back(pose_of(impl_->run.sim->view(i)));
  return out;
}

double Simulation::coloured_area() const { return impl_->run.sim->floor_coloured_area(); }

Image Simulation::floor_image(double pixels_per_metre) const {
  if (!(pixels_per_metre > 0) || pixels_per_metre > 10000) {
    throw Error("floor_image: pixels_per_metre must be in (0, 10000]");
  }
  const auto& a = impl_->run.sim->arena();
  const double w = a.floor_x_max - a.floor_x_min, h = a.floor_y_max - a.floor_y_min;
  Image out;
  out.width = std::max(1, static_cast<int>(std::lround(w * pixels_per_metre)));
  out.height = std::max(1, static_cast<int>(std::lround(h * pixels_per_metre)));
  if (static_cast<double>(out.width) * out.height > 1e8) {
    throw Error("floor_image: " + std::to_string(out.width) + " x " + std::to_string(out.height) +
                " pixels: too many, lower pixels_per_metre");
  }
  out.rgb.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
  // Row 0 is the floor's top edge (largest y), as a picture is looked at.
  for (int row = 0; row < out.height; ++row) {
    for (int col = 0; col < out.width; ++col) {
      const Eigen::Vector2d p(a.floor_x_min + (col + 0.5) * w / out.width,
                              a.floor_y_max - (row + 0.5) * h / out.height);
      const Eigen::Vector3d c = impl_->run.sim->floor_rgb(p);
      auto* px = out.rgb.data() + (static_cast<std::size_t>(row) * out.width + col) * 3;
      for (int k = 0; k < 3; ++k) {
        px[k] = static_cast<std::uint8_t>(std::lround(std::clamp(c[k], 0.0, 1.0) * 255.0));
      }
    }
  }
  return out;
}

Image Simulation::camera_image(int robot) {
  impl_->check(robot);
  auto* physics = dynamic_cast<automode::PhysicsSimulation*>(impl_->run.sim.get());
  if (!physics) throw Error("camera_image: only the physics profile renders camera images");
  if (!impl_->cameras) {
    throw Error("camera_image: the simulation was defined without cameras (Definition::cameras)");
  }
  return guarded([&] {
    cv::Mat image;
    physics->swarm().render_camera(robot, image);
    return image_of(image);
  });
}

MissionResult run_mission(const Definition& d, const std::string& controller, bool record) {
  return guarded([&] {
    const app::ModelSet models = app::load_model_set(sources_of(d));
    return run_one(models, setup_of(d), controller_of(controller, models), record);
  });
}

std::vector<MissionResult> evaluate(const Definition& d, const std::string& controller,
                                    const std::vector<std::uint64_t>& seeds, int threads) {
  if (threads < 1 || threads > app::kMaxJobs) {
    throw Error("evaluate: threads = " + std::to_string(threads) + ": must be in 1.." +
                std::to_string(app::kMaxJobs));
  }
  return guarded([&] {
    const app::ModelSet models = app::load_model_set(sources_of(d));
    const app::RunSetup base = setup_of(d);
    const app::ControllerChoice choice = controller_of(controller, models);
    std::vector<MissionResult> out(seeds.size());
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    std::exception_ptr error;
    auto work = [&] {
      for (std::size_t k; (k = next++) < seeds.size();) {
        try {
          app::RunSetup s = base;
          s.seed = seeds[k];
          out[k] = run_one(models, s, choice, false);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex);
          if (!error) error = std::current_exception();
          next = seeds.size();
        }
      }
    };
    // The command line's pool: a thread the system refuses leaves the work to the others.
    app::run_on_threads(
        std::min<int>(threads, static_cast<int>(std::max<std::size_t>(seeds.size(), 1))), work);
    if (error) std::rethrow_exception(error);
    return out;
  });
}

std::string version() { return HABANERO_VERSION; }

std::string default_models_dir() {
  if (const char* env = std::getenv("HABANERO_MODELS"); env && *env) return env;
  const auto installed = installed_models();
  if (!installed.empty() && std::filesystem::exists(installed / "epuck.xml")) {
    return installed.string();
  }
  return HABANERO_MODELS_DIR;
}

}  // namespace habanero
