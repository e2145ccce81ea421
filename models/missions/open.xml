<?xml version="1.0"?>
<!-- Validation scene: the open 20 x 20 m floor, one robot by default, no objective (score 0). -->
<mission name="open">
  <arena file="../arenas/open.xml"/>
  <run robots="1" duration="10"/>
  <start shape="ellipse" x="0" y="0" half_x="0.5" half_y="0.5" yaw="0" min_separation="0.08"/>
</mission>
