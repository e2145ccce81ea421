#pragma once
// The start poses ARGoS3 gives a run of the original Habanero stack with a given random seed
// (docs/argos.md, "Start positions"), so that a profile that stands for that stack can start
// every robot where the original does, seed for seed.
//
// What the original does, read in ARGoS3 3.0.0-beta48 and the Habanero loop functions:
// * Every random number comes from one ARGoS category ("argos") seeded with the run's seed: a
//   seeder (MT19937, init_genrand(seed)) gives each generator created in the category its seed
//   in creation order, Uniform(1, 2^32 - 1), and each generator is an MT19937 of its own.
//   Uniform(lo, hi) = v / (2^32 - 1) * (hi - lo) + lo for its next 32-bit output v.
// * The scenario's <distribute> first places the e-pucks uniformly in [-1, 1]^2 with the
//   simulator's generator (the first one created), drawing x, y and then three Gaussian
//   orientation angles (Box-Muller, polar form: pairs of Uniform(-1, 1) until inside the unit
//   circle) per trial, and draws again while the new robot overlaps one already placed or any
//   body of the arena (ARGoS adds every other entity of the arena before it distributes). The
//   position passes through an XML attribute, so it is kept to 6 significant digits. Every
//   trial creates the robot's sensors and actuators, some of which create generators.
// * The loop functions' generator is created next; they move each robot in turn (in the order
//   of the robots' ids as strings) to a pose drawn from the mission's formula, then a yaw
//   Uniform(0, 2 pi), and draw again while it would overlap a wall, a box or another robot
//   where it stands now (robots not yet moved stand where <distribute> put them).
// The number of generators created before the loop functions' (`generators_before`, plus
// `generators_per_trial` for every trial of <distribute>) is the one constant that is not in
// the code's arithmetic: it was counted on the reference build (docs/argos.md).
#include <cstdint>
#include <vector>

#include "world/arena.h"
#include "world/scenario.h"

namespace habanero::world {

struct ArgosStartSetup {
  double robot_radius = 0.035;      ///< m: the original's e-puck body
  double distribute_half = 1.0;     ///< m: <distribute> draws in [-half, half]^2
  int distribute_max_trials = 100;  ///< per robot, then the original fails
  int generators_before = 0;        ///< generators created before <distribute>'s first trial
  int generators_per_trial = 0;     ///< generators one robot's creation makes
  int generators_after = 0;         ///< between <distribute> and the loop functions
};

/// The original's start poses for `n` robots and random seed `seed` (ARGoS3 takes 32 bits):
/// the mission's region gives the formula (kRing: AGGREGATION's and STOP's; kRectangle with
/// region.argos_draws: DECISION MAKING's x then y, RENDEZVOUS POINT's y then x). `arena`'s
/// boxes and cylinders are the obstacles.
/// Throws UsageError when a robot cannot be placed within the original's trial limits (1000 for
/// the loop functions), as the original would stop.
std::vector<Pose2> argos_start_poses(const StartRegion& region, int n, std::uint32_t seed,
                                     const ArenaModel& arena, const ArgosStartSetup& setup);

}  // namespace habanero::world
