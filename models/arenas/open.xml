<?xml version="1.0"?>
<!-- Validation arena: a 20 x 20 m white floor without walls, for motion tests far from
     anything. -->
<arena name="open">
  <floor x_min="-10" x_max="10" y_min="-10" y_max="10" colour="white"/>
</arena>
