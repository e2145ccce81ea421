<?xml version="1.0"?>
<!-- STOP (the Habanero paper; the original loop functions: docs/argos.md): one block drawn at random turns blue at t ~ U[70, 90] s; minimise
     F_s = sum over steps up to t of the robots stopped + sum after t of the robots moving
     ("moving": displaced more than 0.5 mm since the previous step). -->
<mission name="stop">
  <arena file="../arenas/octagon.xml"/>
  <run robots="8" duration="180"/>
  <!-- Start: the original loop function's formula (HabStLoopFunc::GetRandomPosition of the
       Habanero loop functions; the paper only says "an elliptical region"): a jittered
       elliptical ring of semi-axes 0.35 x 0.49 m (radius 0.35, y stretched by 1.4), uniform
       jitter of +-0.175 x +-0.245 m, angle -pi a/b with a <= b drawn from U(0, 1), so only
       the lower half of the ring (the original's choice for STOP); yaw uniform; a draw
       overlapping a placed robot is drawn again (0.07 m: two body radii, as ARGoS's
       placement check). -->
  <start shape="ring" x="0" y="0" half_x="0.35" half_y="0.49" jitter_x="0.175"
         jitter_y="0.245" arc="lower" yaw="random" min_separation="0.07"/>
  <lights>
    <random colour="blue" at_min="70" at_max="90"/>
  </lights>
  <objective kind="stop" moving_threshold="0.0005"/>
</mission>
