<?xml version="1.0"?>
<!-- Rigid-body solver settings (world::PhysicsModel). Values chosen from the accuracy and cost
     measurements recorded in docs/physics-accuracy.md; see physics.md §2 for the prototype that
     motivated them. -->
<physics>
  <!-- control: RM 4.1 control step, 100 ms (reference.md §1).
       substep: physics sub-step; dWorldStep (dense, exact LCP) at 20 ms meets the motion accuracy
       targets at the lowest cost (docs/physics-accuracy.md). -->
  <step control="0.1" substep="0.02" solver="step" quickstep_iterations="20"
        quickstep_island_bodies="0"/>
  <!-- Standard gravity. -->
  <gravity g="9.81"/>
  <!-- Joint error reduction and mixing: ODE defaults (ERP 0.2) with a stiffer CFM than ODE's
       1e-5 so the hinges do not sag under the chassis (guess, checked by the at-rest test). -->
  <joints erp="0.2" cfm="1e-9"/>
  <!-- Contacts: nearly rigid; penetration is corrected at up to 0.1 m/s. margin: speculative
       contact distance of robot bodies, at least 2 x 0.129 m/s x substep (two robots at full
       speed head-on) so that no sub-step can carry a body into another. robot_wall_friction and
       robot_robot_friction: plastic on painted wood / plastic, guesses (ARGoS's chipmunk e-puck
       uses 0.7 for tyres, nothing for the body); calibrate against tracking data. -->
  <contact erp="0.2" cfm="1e-9" surface_layer="0.0" max_correcting_velocity="0.1"
           robot_wall_friction="0.3" robot_robot_friction="0.3" margin="0.006"/>
  <!-- Photochromic floor grid. 5 mm cells: finer than the camera's floor pixels beyond 6 cm
       (72 bearings: 26 mm at 30 cm) and 5 cells across a thin trail's 24 mm half-maximum width.
       Memory grows with the cells lit, not the arena (photochromic/field.h). Measured trade-off
       (docs/pheromone.md): 2.5 mm cells made a laying swarm's floor 2.2 times dearer with the
       same visible area to 0.6 %. -->
  <floor_field cell_size="0.005"/>
</physics>
