#pragma once
// Control software: the probabilistic finite-state machine of AutoMoDe (docs/original.md §2) and
// the Random-Walk baseline (§9), both reading RM 4.1 inputs and writing RM 4.1 outputs.
#include <memory>
#include <string>
#include <vector>

#include "automode/fsm_spec.h"
#include "automode/modules.h"
#include "robots/epuck/rm41.h"
#include "core/random.h"

namespace habanero::automode {

class Controller {
 public:
  virtual ~Controller() = default;
  /// One 100 ms control step.
  virtual void step(const Rm41Input& in, Rm41Output& out) = 0;
  /// Index of the current state (for rendering and logs); 0 for stateless controllers.
  virtual int state() const { return 0; }
  /// Whether the next step() may read the blobs. If not, the simulation gives it none; if so,
  /// the physics profile renders and perceives the robot's camera image only when a module
  /// first reads them (Rm41Input::seen_blobs; the image's noise is drawn per robot and step, so
  /// skipped frames change nothing else). True unless a controller knows better.
  virtual bool reads_blobs() const { return true; }
};

/// AutoMoDe PFSM semantics: start in state 0. On entering a state its behaviour is reset and
/// executed, and its outgoing conditions are not evaluated on that step. On later steps the
/// behaviour runs, then the outgoing transitions are evaluated in a freshly shuffled order and
/// the first that fires is taken; the new state acts from the next step.
class FsmController : public Controller {
 public:
  FsmController(const FsmSpec& spec, core::RandomStream random, const ModuleOptions& options = {});
  void step(const Rm41Input& in, Rm41Output& out) override;
  int state() const override { return state_; }
  /// The current state's behaviour follows or flees blobs, or (after its entry step) one of its
  /// outgoing conditions looks for them.
  bool reads_blobs() const override;

 private:
  FsmSpec spec_;
  core::RandomStream random_;
  std::vector<Behaviour> behaviours_;
  int state_ = 0;
  bool entering_ = true;
  std::vector<int> order_;
};

/// Random-Walk (docs/original.md §9): straight on; on an obstacle, turn in place for a random number
/// of control steps (Uniform{0..max_turn_steps-1}), then go on. It is the Exploration module
/// without pheromone; `max_turn_steps` is its rwm.
class RandomWalkController : public Controller {
 public:
  RandomWalkController(core::RandomStream random, int max_turn_steps = 20);
  void step(const Rm41Input& in, Rm41Output& out) override;
  bool reads_blobs() const override { return false; }

 private:
  core::RandomStream random_;
  Behaviour exploration_;
};

}  // namespace habanero::automode
