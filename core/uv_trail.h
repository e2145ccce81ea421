#pragma once
// The one encoding of the UV module's setting: the trail a robot lays. The FSM strings' `phe`
// ids (0, 1, 2), the optics' footprints and the robot's module use it; RM 4.1's output counts
// the lit LEDs (0, 3, 9), converted here.

namespace habanero::core {

enum class UvTrail : int { kNone = 0, kThin = 1, kThick = 2 };

/// LEDs lit for a trail: 0, 3 (the thin ring) or 9 (the thick one).
constexpr int uv_leds(UvTrail t) {
  return t == UvTrail::kThick ? 9 : t == UvTrail::kThin ? 3 : 0;
}

/// The trail of `leds` lit LEDs as RM 4.1 reports them: 9 or more thick, 3 or more thin.
constexpr UvTrail uv_trail_of_leds(int leds) {
  return leds >= 9 ? UvTrail::kThick : leds >= 3 ? UvTrail::kThin : UvTrail::kNone;
}

}  // namespace habanero::core
