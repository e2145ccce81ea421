#pragma once
// The seven behaviours and six conditions of AutoMoDe-Habanero (reference.md §2), written
// against RM 4.1 only. Ids and parameters are those of the FSM command line (fsm_spec.h).
#include <Eigen/Core>

#include "automode/fsm_spec.h"
#include "automode/rm41.h"
#include "core/random.h"

namespace habanero::automode {

/// Options where the paper and the original code disagree (reference.md §2); the default
/// follows the paper, `legacy` the code.
struct ModuleOptions {
  /// Waggle. Paper: "rotates in place for a random period of time" — here it turns in place in
  /// a random direction for Uniform{1..waggle_max_steps} control steps, then draws a new
  /// direction and period, as long as the state lasts. Code (legacy): spins one way for ever.
  bool legacy_waggle = false;
  int waggle_max_steps = 20;
};

/// Sum over the 8 sensors of (value, angle) as vectors, length clipped to 1 (RM 4.1 helper).
Eigen::Vector2d proximity_vector(const Rm41Input& in);

/// Wheel speeds that steer along `direction` (robot frame): for its angle t in [0, 2 pi),
/// t in (0, pi) gives right = 1, left = cos t, otherwise left = 1, right = cos t, scaled to
/// 0.12 m/s. A zero vector means straight ahead.
void wheels_towards(const Eigen::Vector2d& direction, Rm41Output& out);

/// Attraction of blobs of `colour` within 4.5-30 cm and the window: sum of (1 / (d_cm + 1),
/// angle) vectors (reference.md §2).
Eigen::Vector2d attraction(const Rm41Input& in, BlobColour colour, FieldOfView fov);

/// True if a blob of `colour` lies within 4.5-30 cm and the window.
bool sees(const Rm41Input& in, BlobColour colour, FieldOfView fov);

BlobColour blob_colour(TargetColour c);
int uv_leds(PheromoneTrail t);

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
  BehaviourSpec spec_;
  ModuleOptions options_;
  // Exploration and Waggle: steps of turning left, direction (+1 left, -1 right).
  int turn_steps_ = 0;
  int turn_direction_ = 1;
};

/// Whether a transition's condition fires this step: its trigger holds and a Bernoulli draw of
/// probability p succeeds (the draw is made only when the trigger holds).
bool condition_fires(const ConditionSpec& spec, const Rm41Input& in, core::RandomStream& random);

}  // namespace habanero::automode
