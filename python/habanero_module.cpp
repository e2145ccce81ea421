// Python binding of the library front end (include/habanero/habanero.h): `import habanero`.
// Definitions are keyword arguments (mission="aggregation", profile="abstract", seed=3, ...);
// poses, trajectories, sensor arrays and images come back as numpy arrays. docs/library.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <set>
#include <string>

#include "habanero/habanero.h"

namespace py = pybind11;

namespace {

// The fields of habanero::Definition, as keyword arguments; anything else is an error.
habanero::Definition definition_of(const py::kwargs& kw, const std::set<std::string>& extra = {}) {
  habanero::Definition d;
  for (const auto& item : kw) {
    const std::string key = py::cast<std::string>(item.first);
    const py::handle v = item.second;
    if (key == "models_dir") d.models_dir = py::cast<std::string>(py::str(v));
    else if (key == "mission") d.mission = py::cast<std::string>(py::str(v));
    else if (key == "profile") d.profile = py::cast<std::string>(py::str(v));
    else if (key == "robot_file") d.robot_file = py::cast<std::string>(py::str(v));
    else if (key == "physics_file") d.physics_file = py::cast<std::string>(py::str(v));
    else if (key == "material_file") d.material_file = py::cast<std::string>(py::str(v));
    else if (key == "overrides") d.overrides = py::cast<std::vector<std::string>>(v);
    else if (key == "robots") d.robots = py::cast<int>(v);
    else if (key == "duration") d.duration = py::cast<double>(v);
    else if (key == "seed") d.seed = py::cast<std::uint64_t>(v);
    else if (key == "noise") d.noise = py::cast<bool>(v);
    else if (key == "cameras") d.cameras = py::cast<bool>(v);
    else if (!extra.count(key)) {
      throw py::type_error("unexpected keyword argument '" + key +
                           "' (a definition takes models_dir, mission, profile, robot_file, "
                           "physics_file, material_file, overrides, robots, duration, seed, "
                           "noise, cameras)");
    }
  }
  return d;
}

py::array_t<double> pose_array(const std::vector<habanero::Pose>& poses) {
  py::array_t<double> a({static_cast<py::ssize_t>(poses.size()), py::ssize_t{6}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto& p = poses[i];
    const double v[6] = {p.x, p.y, p.z, p.yaw, p.pitch, p.roll};
    for (int k = 0; k < 6; ++k) m(static_cast<py::ssize_t>(i), k) = v[k];
  }
  return a;
}

py::array_t<std::uint8_t> image_array(const habanero::Image& image) {
  py::array_t<std::uint8_t> a({static_cast<py::ssize_t>(image.height),
                               static_cast<py::ssize_t>(image.width), py::ssize_t{3}});
  std::copy(image.rgb.begin(), image.rgb.end(), a.mutable_data());
  return a;
}

py::dict result_dict(const habanero::MissionResult& r) {
  py::dict d;
  d["score"] = r.score;
  d["cost"] = r.cost;
  d["steps"] = r.steps;
  d["warnings"] = r.warnings;
  d["health"] = r.health;
  if (!r.trajectory.empty()) {
    const auto steps = static_cast<py::ssize_t>(r.trajectory.size());
    const auto robots = static_cast<py::ssize_t>(r.trajectory.front().size());
    py::array_t<double> a({steps, robots, py::ssize_t{6}});
    auto m = a.mutable_unchecked<3>();
    for (py::ssize_t s = 0; s < steps; ++s) {
      for (py::ssize_t i = 0; i < robots; ++i) {
        const auto& p = r.trajectory[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)];
        const double v[6] = {p.x, p.y, p.z, p.yaw, p.pitch, p.roll};
        for (int k = 0; k < 6; ++k) m(s, i, k) = v[k];
      }
    }
    d["trajectory"] = a;
  }
  return d;
}

}  // namespace

PYBIND11_MODULE(habanero, m) {
  m.doc() =
      "Habanero: physics-accurate simulation and automatic design of pheromone-laying e-puck "
      "swarms. Poses are [x, y, z, yaw, pitch, roll] in m and rad.";
  py::register_exception<habanero::Error>(m, "Error", PyExc_RuntimeError);

  m.def("version", &habanero::version);
  m.def("default_models_dir", &habanero::default_models_dir);

  m.def(
      "run_mission",
      [](const std::string& controller, bool record, const py::kwargs& kw) {
        const auto d = definition_of(kw);
        habanero::MissionResult r;
        {
          py::gil_scoped_release release;
          r = habanero::run_mission(d, controller, record);
        }
        return result_dict(r);
      },
      py::arg("controller"), py::arg("record") = false,
      "Runs the definition's mission (keyword arguments: mission, profile, robots, duration, "
      "seed, noise, overrides, ...) with `controller` on every robot: an AutoMoDe FSM string, "
      "'random-walk', 'nn:FILE' or 'wheels:L,R'. Returns a dict: score, cost, steps, warnings, "
      "health, and with record=True trajectory, an array [step, robot, 6].");

  m.def(
      "evaluate",
      [](const std::string& controller, const std::vector<std::uint64_t>& seeds, int threads,
         const py::kwargs& kw) {
        const auto d = definition_of(kw);
        std::vector<habanero::MissionResult> rs;
        {
          py::gil_scoped_release release;
          rs = habanero::evaluate(d, controller, seeds, threads);
        }
        py::array_t<std::uint64_t> seed(static_cast<py::ssize_t>(seeds.size()));
        py::array_t<double> score(static_cast<py::ssize_t>(rs.size())),
            cost(static_cast<py::ssize_t>(rs.size()));
        py::array_t<int> warnings(static_cast<py::ssize_t>(rs.size()));
        for (std::size_t k = 0; k < rs.size(); ++k) {
          seed.mutable_at(k) = seeds[k];
          score.mutable_at(k) = rs[k].score;
          cost.mutable_at(k) = rs[k].cost;
          warnings.mutable_at(k) = rs[k].warnings;
        }
        py::dict out;
        out["seed"] = seed;
        out["score"] = score;
        out["cost"] = cost;
        out["warnings"] = warnings;
        return out;
      },
      py::arg("controller"), py::arg("seeds"), py::arg("threads") = 1,
      "One run per seed on `threads` threads (the same results for any thread count). Returns "
      "a dict of arrays: seed, score, cost, warnings.");

  py::class_<habanero::Simulation>(m, "Simulation",
                                   "One simulation stepped from Python: set_wheels/set_uv, "
                                   "step(), then sensors, poses and images.")
      .def(py::init([](const py::kwargs& kw) {
             const auto d = definition_of(kw);
             return std::make_unique<habanero::Simulation>(d);
           }),
           "Keyword arguments: the definition (mission, profile, robots, seed, noise, cameras, "
           "overrides, ...).")
      .def_property_readonly("robots", &habanero::Simulation::robots)
      .def_property_readonly("time", &habanero::Simulation::time)
      .def_property_readonly("control_step", &habanero::Simulation::control_step)
      .def_property_readonly("steps", &habanero::Simulation::steps)
      .def_property_readonly("mission", &habanero::Simulation::mission)
      .def_property_readonly("profile", &habanero::Simulation::profile)
      .def_property_readonly("model_hash", &habanero::Simulation::model_hash)
      .def("set_wheels", &habanero::Simulation::set_wheels, py::arg("robot"), py::arg("left"),
           py::arg("right"), "Wheel speeds for the coming steps, m/s.")
      .def("set_uv", &habanero::Simulation::set_uv, py::arg("robot"), py::arg("leds"),
           "UV LEDs lit: 0, 3 (thin trail) or 9 (thick trail).")
      .def(
          "step",
          [](habanero::Simulation& s, int n) {
            if (n < 0) throw py::value_error("step: n must be >= 0");
            py::gil_scoped_release release;
            for (int k = 0; k < n; ++k) s.step();
          },
          py::arg("n") = 1, "n control steps of the whole swarm.")
      .def(
          "sensors",
          [](const habanero::Simulation& s, int robot) {
            const auto r = s.sensors(robot);
            py::dict d;
            d["proximity"] = py::array_t<double>(8, r.proximity.data());
            d["proximity_angle"] = py::array_t<double>(8, r.proximity_angle.data());
            d["ground"] = r.ground;
            py::array_t<double> blobs({static_cast<py::ssize_t>(r.blobs.size()), py::ssize_t{3}});
            auto b = blobs.mutable_unchecked<2>();
            for (std::size_t k = 0; k < r.blobs.size(); ++k) {
              const auto i = static_cast<py::ssize_t>(k);
              b(i, 0) = static_cast<double>(static_cast<int>(r.blobs[k].colour));
              b(i, 1) = r.blobs[k].angle;
              b(i, 2) = r.blobs[k].distance;
            }
            d["blobs"] = blobs;
            return d;
          },
          py::arg("robot"),
          "RM 4.1 inputs: proximity (8), proximity_angle (8), ground, and blobs [colour, angle, "
          "distance] (colour 0..5: red, green, blue, cyan, yellow, magenta; with cameras=True).")
      .def("pose", [](const habanero::Simulation& s, int robot) {
             return pose_array({s.pose(robot)}).attr("reshape")(6);
           }, py::arg("robot"))
      .def("poses", [](const habanero::Simulation& s) { return pose_array(s.poses()); },
           "Every robot's pose, an array [robot, 6].")
      .def("coloured_area", &habanero::Simulation::coloured_area)
      .def(
          "floor_image",
          [](const habanero::Simulation& s, double ppm) { return image_array(s.floor_image(ppm)); },
          py::arg("pixels_per_metre") = 200.0,
          "The floor from above, an RGB array [row, column, 3] (row 0 at the largest y).")
      .def(
          "camera_image",
          [](habanero::Simulation& s, int robot) { return image_array(s.camera_image(robot)); },
          py::arg("robot"), "Robot's camera image (physics profile, cameras=True), RGB [bearing, distance bin, 3].");
}
