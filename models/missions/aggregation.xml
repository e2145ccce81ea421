<?xml version="1.0"?>
<!-- AGGREGATION (the Habanero paper; the original loop functions: docs/argos.md): no lit block; minimise F_a = sum over the 100 ms steps of
     the mean pairwise distance between robots (normalisation="robots" divides the sum of pair
     distances by N instead, as the original loop function does). 8 robots, 180 s (the paper;
     the original scenario file runs 120 s). -->
<mission name="aggregation">
  <arena file="../arenas/octagon.xml"/>
  <run robots="8" duration="180"/>
  <!-- Start: the original loop function's formula (HabAgLoopFunc::GetRandomPosition of the
       Habanero loop functions; the paper only says "an elliptical region"): a jittered
       elliptical ring of semi-axes 0.35 x 0.49 m (radius 0.35, y stretched by 1.4), uniform
       jitter of +-0.175 x +-0.245 m, angle -pi a/b with a <= b drawn from U(-1, 1); yaw uniform; a draw
       overlapping a placed robot is drawn again (0.07 m: two body radii, as ARGoS's
       placement check). -->
  <start shape="ring" x="0" y="0" half_x="0.35" half_y="0.49" jitter_x="0.175"
         jitter_y="0.245" arc="full" yaw="random" min_separation="0.07"/>
  <objective kind="aggregation" normalisation="pairs"/>
</mission>
