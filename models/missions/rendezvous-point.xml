<?xml version="1.0"?>
<!-- RENDEZVOUS POINT (docs/original.md §5): blue on the 4 blocks of the bottom-right, green on the
     4 of the bottom-left, switched off at U[70, 90] s; a wall of two boxes leaves a central gate
     (arena octagon-gate). Maximise F_r = K_in - K_out at the end, "in" being the green region
     x <= -0.17, y <= -0.10. Start: the paper says "the left side", the original code draws
     x = 0.35 U(-1, 1), y = 0.5 + 0.3 U(0, 1): the code's region is used (it is the one the
     published scores come from). -->
<mission name="rendezvous-point">
  <arena file="../arenas/octagon-gate.xml"/>
  <run robots="8" duration="180"/>
  <!-- argos_draws: the original loop functions draw y first (0.5 + 0.3 U(0, 1)), then x
       (0.35 U(-1, 1)); used only by a profile that starts robots where ARGoS3 does. -->
  <start shape="rectangle" x="0" y="0.65" half_x="0.35" half_y="0.15" yaw="random"
         min_separation="0.08" argos_draws="y-then-x"/>
  <lights>
    <group blocks="sideE-0.50 sideE-0.25 cornerSE endS+0.25" colour="blue" off_min="70"
           off_max="90"/>
    <group blocks="sideW-0.50 sideW-0.25 cornerSW endS-0.25" colour="green" off_min="70"
           off_max="90"/>
  </lights>
  <objective kind="rendezvous-point">
    <region x_max="-0.17" y_max="-0.10"/>
  </objective>
</mission>
