<?xml version="1.0"?>
<!-- The missions' octagon without an objective (score 0): 8 robots for 180 s (docs/original.md §5),
     started uniformly in x in [-0.455, 0.455], y in [-0.705, 0.705] with random yaw. -->
<mission name="octagon">
  <arena file="../arenas/octagon.xml"/>
  <run robots="8" duration="180"/>
  <start shape="rectangle" x="0" y="0" half_x="0.455" half_y="0.705" yaw="random"
         min_separation="0.08"/>
</mission>
