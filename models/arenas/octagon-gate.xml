<?xml version="1.0"?>
<!-- RENDEZVOUS POINT's arena: the octagon below plus a wall of two boxes 0.4 x 0.063 x 0.15 m
     centred at (+-0.36, -0.10), leaving a central gate |x| < 0.16 (docs/original.md §5).
     The missions' elongated octagon (docs/original.md §5): 20 wall blocks 0.01 x 0.25 x 0.1 m,
     side walls at x = +-0.565 (centres y in {0, +-0.25, +-0.5}), end walls at y = +-0.81
     (centres x in {0, +-0.25}), corner blocks at (+-0.47, +-0.7175) turned +-45 degrees. Each
     block carries LEDs facing inward at 0.067 m (off here; missions light them). White
     photochromic floor. Written from the reference dimensions. -->
<arena name="octagon-gate">
  <floor x_min="-0.6" x_max="0.6" y_min="-0.85" y_max="0.85" colour="white"/>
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
  <box name="gateW" x="-0.36" y="-0.10" size_x="0.4" size_y="0.063" size_z="0.15"/>
  <box name="gateE" x="0.36" y="-0.10" size_x="0.4" size_y="0.063" size_z="0.15"/>
</arena>
