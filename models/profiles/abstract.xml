<?xml version="1.0"?>
<!-- The `abstract` fidelity profile: the ORIGINAL ARGoS abstraction of the Habanero
     experiments, kept to compare against the physics profile in reality-gap studies
     (automode/abstract_sim.h). Units: metres, seconds, control steps. Sources:
     ../shared/spec/reference.md §1 (RM 4.1, ARGoS geometry), §6 (the original's pheromone),
     physics.md §5 (ARGoS camera). Sensor angles, the proximity curve, the ground sensors and
     their filter, and the noise levels are not repeated here: they come from epuck.xml. -->
<profile kind="abstract">
  <!-- radius 0.035, wheel_separation 0.053: the geometry of the original simulator's e-puck
       (reference.md §1). -->
  <robot radius="0.035" wheel_separation="0.053"/>
  <!-- control 0.1 s: RM 4.1 control step (10 per second); the pheromone timer counts these. -->
  <step control="0.1"/>
  <!-- Overlaps of circles (robots) with rectangles (blocks) and circles (cylinders) are
       resolved by moving the robots apart, sweeping the contacts up to `iterations` times
       (Gauss-Seidel), stopping early once nothing overlaps. iterations 16: guess, measured:
       8 robots jammed into an octagon corner at full speed keep every overlap below 0.2 mm
       (8 sweeps left 1.4 mm); 20 robots need about 32. margin 0.035 m: pairs and obstacles
       closer than touching plus this, after the move, are the contacts swept (guess: 3 steps
       of motion at 0.12 m/s). tolerance 0.001 m: an overlap left above this counts as a
       warning (guess, the physics profile's penetration scale). -->
  <collisions iterations="16" margin="0.035" tolerance="0.001"/>
  <!-- The original's 2052 virtual floor LEDs at 3 cm pitch (reference.md §6); here the grid
       covers the arena's floor extent. Each tick every cell whose centre lies within thin_radius
       (3 UV LEDs) or thick_radius (9 UV LEDs) of the robot CENTRE is set to timer = 400 ticks
       (40 s at 0.1 s) and shows magenta until the timer runs out: binary, no dose, no fade. -->
  <pheromone pitch="0.03" timer="400" thin_radius="0.02" thick_radius="0.045"/>
  <!-- Omnidirectional camera oracle: every magenta cell and every lit LED within `range`
       (horizontal distance from the robot centre) is a blob, exact, no pixels, no noise (ARGoS,
       physics.md §5). range 0.335: the floor radius the ARGoS turret sees from 0.122 m with a
       70 degree aperture (0.122 tan 70 = 0.335, reference.md §1). The same horizontal range is
       used for LEDs: taken literally the cone would reach LEDs 0.067 m high only within
       0.055 tan 70 = 0.151 m, which contradicts the missions' use of wall colours up to the
       modules' 0.30 m window; choice documented as a guess. -->
  <camera range="0.335"/>
  <!-- LEDs of a lit block: reference.md §5 says 2 coloured LEDs facing inward. Their position
       along the block is not recorded; guess: a quarter of the block's length either side of
       its middle (+-0.0625 m on a 0.25 m wall block), on the face toward the floor's centre.
       along: fraction of the block's long side, 0 = middle, +-0.5 = ends. -->
  <leds>
    <led along="-0.25"/>
    <led along="0.25"/>
  </leds>
</profile>
