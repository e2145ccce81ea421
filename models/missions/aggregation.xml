<?xml version="1.0"?>
<!-- AGGREGATION (reference.md §5): no lit block; minimise F_a = sum over the 100 ms steps of
     the mean pairwise distance between robots (normalisation="robots" divides the sum of pair
     distances by N instead, as the original loop function does). 8 robots, 180 s (the paper).
     Start: "an elliptical region around the centre"; its semi-axes are not published:
     0.35 x 0.55 m is a guess that fits 8 robots well apart inside the octagon. -->
<mission name="aggregation">
  <arena file="../arenas/octagon.xml"/>
  <run robots="8" duration="180"/>
  <start shape="ellipse" x="0" y="0" half_x="0.35" half_y="0.55" yaw="random"
         min_separation="0.08"/>
  <objective kind="aggregation" normalisation="pairs"/>
</mission>
