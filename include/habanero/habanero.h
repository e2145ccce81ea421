#pragma once
// Habanero's library front end: define a simulation, step it with your own control code or run
// a mission with AutoMoDe control software, read poses, sensors, the floor and camera images.
// Only standard C++ types cross this header (ODE, OpenCV and Eigen stay inside the library), so
// a program needs nothing but this header and `find_package(Habanero)` (docs/library.md).
//
//   habanero::Definition d;                 // the command line's defaults
//   d.mission = "aggregation";
//   auto r = habanero::run_mission(d, "--nstates 1 --s0 0 --rwm0 50");
//   std::cout << r.score << "\n";
//
// Errors (a bad model file, FSM string or argument) throw habanero::Error with the same
// message the command line prints.
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace habanero {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What to simulate. Every field defaults to what `habanero simulate` does without the flag.
struct Definition {
  /// Folder of the model files; empty: the environment variable HABANERO_MODELS, else the
  /// installed models (share/habanero/models beside the library), else the source tree's.
  std::string models_dir;
  /// A mission name (models/missions/NAME.xml: open, aggregation, decision-making,
  /// rendezvous-point, stop, ...) or a mission file.
  std::string mission = "open";
  /// `physics` (ODE e-pucks, photochromic floor, rendered camera) or `abstract` (the original
  /// ARGoS3 abstraction), or a profile file.
  std::string profile = "physics";
  /// Empty: the models folder's epuck.xml, physics.xml, floor/phormica.xml.
  std::string robot_file, physics_file, material_file;
  /// PATH=VALUE overrides of model parameters, as `--set` (e.g. "epuck.noise.wheels=0").
  std::vector<std::string> overrides;
  int robots = 0;          ///< 0: the mission's
  double duration = 0.0;   ///< s; 0: the mission's
  std::uint64_t seed = 1;  ///< master seed of every random stream
  bool noise = true;       ///< sensor and actuator noise
  /// Render the cameras (physics profile) so that Simulation::sensors() reports blobs; run_mission
  /// renders them whenever its controller looks.
  bool cameras = false;
};

/// A robot's pose: position (m) and orientation (rad; z, pitch and roll are 0 in the abstract
/// profile).
struct Pose {
  double x = 0, y = 0, z = 0, yaw = 0, pitch = 0, roll = 0;
};

enum class Colour { red, green, blue, cyan, yellow, magenta };

/// A coloured blob the omnidirectional camera reports (magenta: the pheromone).
struct Blob {
  Colour colour = Colour::red;
  double angle = 0.0;     ///< bearing in the robot frame, rad, counter-clockwise, 0 ahead
  double distance = 0.0;  ///< m
};

/// A robot's sensors as its control software reads them (reference model RM 4.1).
struct Sensors {
  std::array<double, 8> proximity{};        ///< in [0, 1]
  std::array<double, 8> proximity_angle{};  ///< rad
  double ground = 1.0;                      ///< 0 black, 0.5 grey, 1 white (filtered)
  std::vector<Blob> blobs;                  ///< with Definition::cameras
};

/// An 8-bit RGB image, row-major, 3 bytes per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

/// One simulation, stepped by its caller: write actuators, step(), read sensors and poses.
class Simulation {
 public:
  /// Loads and checks the models, places the robots for the seed. Throws Error.
  explicit Simulation(const Definition& definition);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  int robots() const;
  double time() const;          ///< simulated, s
  double control_step() const;  ///< s per step()
  /// The mission's length in control steps (Definition::duration or the mission's).
  long steps() const;
  std::string mission() const;
  std::string profile() const;
  /// FNV-1a 64 of the resolved model set (the provenance every output of the tool records).
  std::string model_hash() const;

  /// Robot `robot`'s sensors at the end of the last step. Throws Error for a bad index.
  Sensors sensors(int robot) const;
  /// Wheel speeds for the coming steps, m/s (clamped to the robot model's command limit).
  void set_wheels(int robot, double left, double right);
  /// UV LEDs lit for the coming steps: 0, 3 (thin trail) or 9 (thick trail).
  void set_uv(int robot, int leds);
  /// One control step of the whole swarm.
  void step();

  Pose pose(int robot) const;
  std::vector<Pose> poses() const;
  /// Floor area the camera would see as magenta now, m^2.
  double coloured_area() const;
  /// The floor seen from above over the arena's floor extent (pheromone trails, patches).
  Image floor_image(double pixels_per_metre = 200.0) const;
  /// Robot `robot`'s camera image now (physics profile): rows are bearings, columns distance
  /// bins (the polar layout of docs/pheromone.md). Throws Error in the abstract profile.
  Image camera_image(int robot);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct MissionResult {
  double score = 0.0;  ///< the mission's objective F
  double cost = 0.0;   ///< what a design minimises (F or -F)
  long steps = 0;
  int warnings = 0;
  std::vector<std::string> health;  ///< run health messages (robot tipped over, ...)
  /// With `record`: every robot's pose after every control step, trajectory[step][robot]
  /// (step 0 is the start).
  std::vector<std::vector<Pose>> trajectory;
};

/// Runs the mission of `definition` with `controller` on every robot: an AutoMoDe FSM string
/// ("--nstates 1 --s0 0 --rwm0 50"), "random-walk", "nn:FILE" (an EvoPheromone network) or
/// "wheels:L,R" (constant wheel speeds, m/s). The same score as `habanero simulate`.
MissionResult run_mission(const Definition& definition, const std::string& controller,
                          bool record = false);

/// One run per seed of `seeds` (each replacing definition.seed) on `threads` threads; results
/// in the seeds' order, the same for any thread count.
std::vector<MissionResult> evaluate(const Definition& definition, const std::string& controller,
                                    const std::vector<std::uint64_t>& seeds, int threads = 1);

/// The library's version, "MAJOR.MINOR.PATCH".
std::string version();
/// The models folder an empty Definition::models_dir means.
std::string default_models_dir();

}  // namespace habanero
