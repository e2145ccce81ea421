#pragma once
// The seven behaviours and six conditions of AutoMoDe-Habanero (docs/original.md §2), written
// against RM 4.1 only. Ids and parameters are those of the FSM command line (fsm_spec.h).
#include <Eigen/Core>

#include "automode/fsm_spec.h"
#include "robots/epuck/rm41.h"
#include "core/model.h"
#include "core/random.h"

namespace habanero::automode {

/// Where the original AutoMoDe-Habanero code (the public fork that the ARGoS3 reference tables
/// of tests/data/argos/ were recorded with) does something other than this project's reading of
/// the paper, both are available; the profile files choose (<modules> in
/// models/profiles/*.xml: the abstract profile, whose job is to be the original stack, takes
/// the original's; the physics profile this project's reading). Each field's default is the
/// project's reading.
struct ModuleOptions {
  /// Waggle. Paper: "rotates in place for a random period of time" — here it turns in place in
  /// a random direction for Uniform{1..waggle_max_steps} control steps, then draws a new
  /// direction and period, as long as the state lasts. Code (legacy): spins one way for ever.
  bool legacy_waggle = false;
  int waggle_max_steps = 20;
  /// The colour Go-to-Pheromone and Avoid-Pheromone steer by: magenta, the pheromone. The
  /// original fork asks its colour table for id 6, which is cyan in simulation: nothing in the
  /// arenas is cyan, so there both behaviours never see a target (Go-to-Pheromone drives
  /// straight ahead avoiding obstacles). Pheromone-Detected looks for magenta in both.
  BlobColour pheromone_behaviour_colour = BlobColour::kMagenta;
  /// Exploration as the original code steps it: on the step an obstacle is detected the robot
  /// still drives forward; it then turns for max(N, 1) steps with N ~ Uniform{0..rwm-1}, and
  /// every turn is preceded by such a forward step. Otherwise (default) the turn of N steps
  /// starts on the detection step and may be followed by another at once.
  bool original_exploration = false;
  /// Go-to-Colour / Go-to-Pheromone with no target in view: the original steers along
  /// (vel, 0) - 6 prox (forward, bent by obstacles); the default steers along -6 prox (and
  /// straight ahead when nothing is near).
  bool original_goto_without_target = false;
};

/// Reads the optional <modules waggle="revised|original" pheromone_behaviours="magenta|cyan"
/// exploration="revised|original" goto_without_target="revised|original"/> child of a profile
/// root; absent attributes (or element) keep ModuleOptions' defaults (this project's reading).
ModuleOptions read_module_options(const core::ModelNode& profile_root);

/// Sum over the 8 sensors of (value, angle) as vectors, length clipped to 1 (RM 4.1 helper).
Eigen::Vector2d proximity_vector(const Rm41Input& in);

/// Wheel speeds that steer along `direction` (robot frame): for its angle t in [0, 2 pi),
/// t in (0, pi) gives right = 1, left = cos t, otherwise left = 1, right = cos t, scaled to
/// 0.12 m/s. A zero vector means straight ahead.
void wheels_towards(const Eigen::Vector2d& direction, Rm41Output& out);

/// Attraction of blobs of `colour` within 4.5-30 cm and the window: sum of (1 / (d_cm + 1),
/// angle) vectors (docs/original.md §2).
Eigen::Vector2d attraction(const Rm41Input& in, BlobColour colour, FieldOfView fov);

/// True if a blob of `colour` lies within 4.5-30 cm and the window.
bool sees(const Rm41Input& in, BlobColour colour, FieldOfView fov);

BlobColour blob_colour(TargetColour c);
using core::uv_leds;  // LEDs of a trail (core/uv_trail.h)

/// A behaviour module with its per-activation state.
class Behaviour {
 public:
  Behaviour(const BehaviourSpec& spec, const ModuleOptions& options)
      : spec_(spec), options_(options) {}
  /// Called on entering the state.
  void reset();
  /// One control step: sets wheels and the UV module.
  void step(const Rm41Input& in, core::RandomStream& random, Rm41Output& out);
  const BehaviourSpec& spec() const { return spec_; }

 private:
  void explore_as_original(const Eigen::Vector2d& prox, core::RandomStream& random,
                           Rm41Output& out);

  BehaviourSpec spec_;
  ModuleOptions options_;
  // Exploration and Waggle: steps of turning left, direction (+1 left, -1 right).
  int turn_steps_ = 0;
  int turn_direction_ = 1;
  // Exploration, original stepping: a turn decided on a forward step, done from the next one.
  bool turn_pending_ = false;
};

/// Whether a transition's condition fires this step: its trigger holds and a Bernoulli draw of
/// probability p succeeds (the draw is made only when the trigger holds).
bool condition_fires(const ConditionSpec& spec, const Rm41Input& in, core::RandomStream& random);

}  // namespace habanero::automode
