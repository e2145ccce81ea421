<?xml version="1.0"?>
<!-- The missions' elongated octagon (docs/original.md §5): 20 wall blocks 0.01 x 0.25 x 0.1 m,
     side walls at x = +-0.565 (centres y in {0, +-0.25, +-0.5}), end walls at y = +-0.81
     (centres x in {0, +-0.25}), corner blocks at (+-0.47, +-0.7175) turned +-45 degrees. Each
     block carries LEDs facing inward at 0.067 m (off here; missions light them). White
     photochromic floor. Written from the reference dimensions. -->
<arena name="octagon">
  <floor x_min="-0.6" x_max="0.6" y_min="-0.85" y_max="0.85" colour="white"/>
  <!-- The original's virtual floor LEDs (the Phormica entity of its four scenario files,
       2052 LEDs): 38 columns x 54 rows at 3 cm, centres x = -0.555 .. 0.555, y = -0.795 ..
       0.795. The abstract profile's pheromone grid (sim/pheromone_grid.h); the physics
       profile's photochromic floor ignores it. -->
  <pheromone_grid x="-0.555" y="-0.795" columns="38" rows="54"/>
  <box name="sideE+0.00" x="0.565" y="0" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideE+0.25" x="0.565" y="0.25" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideE-0.25" x="0.565" y="-0.25" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideE+0.50" x="0.565" y="0.5" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideE-0.50" x="0.565" y="-0.5" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideW+0.00" x="-0.565" y="0" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideW+0.25" x="-0.565" y="0.25" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideW-0.25" x="-0.565" y="-0.25" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideW+0.50" x="-0.565" y="0.5" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="sideW-0.50" x="-0.565" y="-0.5" yaw="0.000000" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="endN+0.00" x="0" y="0.81" yaw="1.570796" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="endN+0.25" x="0.25" y="0.81" yaw="1.570796" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="endN-0.25" x="-0.25" y="0.81" yaw="1.570796" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="endS+0.00" x="0" y="-0.81" yaw="1.570796" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="endS+0.25" x="0.25" y="-0.81" yaw="1.570796" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="endS-0.25" x="-0.25" y="-0.81" yaw="1.570796" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="cornerNE" x="0.47" y="0.7175" yaw="0.785398" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="cornerSE" x="0.47" y="-0.7175" yaw="-0.785398" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="cornerNW" x="-0.47" y="0.7175" yaw="-0.785398" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
  <box name="cornerSW" x="-0.47" y="-0.7175" yaw="0.785398" size_x="0.01" size_y="0.25" size_z="0.1">
    <leds colour="off" height="0.067"/>
  </box>
</arena>
