<?xml version="1.0"?>
<!-- STOP (reference.md §5): one block drawn at random turns blue at t ~ U[70, 90] s; minimise
     F_s = sum over steps up to t of the robots stopped + sum after t of the robots moving
     ("moving": displaced more than 0.5 mm since the previous step). Start: elliptical region
     around the centre (semi-axes a guess, as in aggregation). -->
<mission name="stop">
  <arena file="../arenas/octagon.xml"/>
  <run robots="8" duration="180"/>
  <start shape="ellipse" x="0" y="0" half_x="0.35" half_y="0.55" yaw="random"
         min_separation="0.08"/>
  <lights>
    <random colour="blue" at_min="70" at_max="90"/>
  </lights>
  <objective kind="stop" moving_threshold="0.0005"/>
</mission>
