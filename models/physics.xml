<?xml version="1.0"?>
<!-- Rigid-body solver settings (world::PhysicsModel). Values chosen from the accuracy and cost
     measurements recorded in docs/physics.md ("Accuracy and cost frontier", bench_physics
     --frontier); see docs/sources.md §2 for the prototype that motivated them. -->
<physics>
  <!-- control: RM 4.1 control step, 100 ms (docs/original.md §1).
       substep: physics sub-step; dWorldStep (dense, exact LCP) at 100 ms, one sub-step per
       control step, with the contact wheel drive (models/epuck.xml) and the floor margin below,
       meets every motion accuracy target with a margin of three (spin rate -0.30 % against
       1 %) at the lowest cost (docs/physics.md, "Accuracy and cost frontier"). The hinge wheel
       model needs 50 ms for that margin (-0.32 %; -1.26 % at 100 ms). -->
  <step control="0.1" substep="0.1" solver="step" quickstep_iterations="20"
        quickstep_island_bodies="0"/>
  <!-- Standard gravity. -->
  <gravity g="9.81"/>
  <!-- Joint error reduction and mixing (the hinge wheel model's hinges; the contact drive has no
       joints). erp 0.95: each sub-step moves a wheel along a straight
       line while the chassis turns, so it drifts off its hinge anchor by ~r (w h)^2 / 2; with
       ODE's default ERP 0.2 the anchor error settles at five times that, widening the effective
       axle: a spin in place turned 1.65 % slow at 50 ms sub-steps, 0.32 % at 20 ms. At 0.95 the
       error is corrected almost at once: 0.32 % at 50 ms (docs/physics.md). cfm: stiffer than
       ODE's 1e-5 so the hinges do not sag under the chassis (guess, checked by the at-rest
       test). -->
  <joints erp="0.95" cfm="1e-9"/>
  <!-- Contacts: nearly rigid; penetration is corrected at up to 0.1 m/s. margin: speculative
       contact distance of robot bodies, at least 2 x 0.129 m/s x substep (two robots at full
       speed head-on: 0.0258 at 100 ms) so that no sub-step can carry a body into another.
       floor_margin: the same for the wheels and skids against the floor, a contact from 1 mm
       above it on (five times the skids' 0.2 mm clearance; 0.5 and 2 mm gave bit-identical
       runs with the hinge model at 50 ms). Without it a landing skid sank in and was popped out: with the hinge wheels a
       robot driving with wheel noise rocked by up to 5.5 degrees at 50 ms, and with the contact
       drive at 100 ms it tipped over (0.38 degrees with the margin, the skids' catch angle, as
       at 5 ms). robot_wall_friction and robot_robot_friction: plastic on painted wood /
       plastic, guesses (ARGoS's chipmunk e-puck uses 0.7 for tyres, nothing for the body);
       calibrate against tracking data. -->
  <contact erp="0.2" cfm="1e-9" surface_layer="0.0" max_correcting_velocity="0.1"
           robot_wall_friction="0.3" robot_robot_friction="0.3" margin="0.026"
           floor_margin="0.001"/>
  <!-- Photochromic floor grid. 6 mm cells: no coarser than the camera's floor pixels from 6 cm
       out (60 bearings: 6.3 mm at 6 cm, 31 mm at 30 cm) and 4 cells across a thin trail's 24 mm
       half-maximum width. Memory grows with the cells lit, not the arena (photochromic/field.h).
       Measured trade-off (docs/pheromone.md; habanero simulate --wheels 0.1,0.1 --duration 10,
       visible area of a 1 m trail, thick / thin, with the footprint cutoff of uv-ring.xml):
       2.5 mm cells 0.0909 / 0.0426 m^2 (cutoff 1e-4, the fine reference), 5 mm 0.0927 / 0.0442
       (cutoff 1e-3, the setting before 2026-12-12), 6 mm 0.0923 / 0.0437: coarser cells see a
       little more trail at its edges, 6 mm no more than 5 mm did. The trail still fades from
       the camera's view in 51 s (test TrailFade). A laying swarm's floor cost 9.4 us per
       robot-step at 6 mm against 14.3 at 5 mm (bench_swarm; 8.3 with the 3e-3 footprint
       cutoff).
       white_fraction 1e-6, release_interval 10 s: a cell whose coloured fraction is at most
       1e-6 in each population is forgotten (its memory freed; it reads as fresh white floor),
       checked every 10 s; a change of reflectance of 2e-6 of white's, 1/1700 of an 8-bit grey
       level and 1/45,000 of the detection threshold. The bound is reached from the last update
       on after max_p ln(share_p / 1e-6) / k_p = 307 s with floor/phormica.xml's rates, so a
       180 s run releases nothing; a one-hour run keeps only the last ~5 min of trail in memory
       (bench_swarm --floor-memory). Chosen, not measured: 0 keeps every cell ever lit. -->
  <floor_field cell_size="0.006" white_fraction="1e-6" release_interval="10"/>
</physics>
