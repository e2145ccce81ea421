<?xml version="1.0"?>
<!-- DECISION MAKING (docs/original.md §5): green on the 3 blocks of the bottom-left corner, blue on
     the 3 of the top-right corner, both switched off at a time drawn from U[70, 90] s (the
     paper; the original code drew U[85, 90]: set off_min to 85 for it). Maximise
     F_d = sum over steps and robots of I: 1 in the green region (x <= -0.125, y <= -0.375),
     2 in the blue region (x >= 0.125, y >= 0.375). Start uniform in the arena's interior. -->
<mission name="decision-making">
  <arena file="../arenas/octagon.xml"/>
  <run robots="8" duration="180"/>
  <start shape="rectangle" x="0" y="0" half_x="0.455" half_y="0.705" yaw="random"
         min_separation="0.08"/>
  <lights>
    <group blocks="cornerSW sideW-0.50 endS-0.25" colour="green" off_min="70" off_max="90"/>
    <group blocks="cornerNE sideE+0.50 endN+0.25" colour="blue" off_min="70" off_max="90"/>
  </lights>
  <objective kind="decision-making">
    <region x_max="-0.125" y_max="-0.375" weight="1"/>
    <region x_min="0.125" y_min="0.375" weight="2"/>
  </objective>
</mission>
