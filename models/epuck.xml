<?xml version="1.0"?>
<!-- The e-puck (v1) with Linux board, UV ring and omnidirectional turret (robots/epuck).
     Units: metres, kilograms, seconds, radians. Sources: docs/sources.md §1 and
     docs/original.md §1 (RM 4.1); "guess" marks a value that calibration must replace. -->
<epuck>
  <!-- mass: e-puck1 0.15 kg (Webots) / 0.152 kg (Enki) plus Linux board, UV ring and turret:
         guess 0.20 kg.
       radius 0.035: ARGoS and the GCtronic driver. height 0.045: physics.md (0.045-0.05 base).
       clearance 0.002: guess (the body rides just above the floor on its skids).
       com_height 0.0155: 5 mm below the wheel axle as in Webots (CoM z 0.015, axle z 0.02),
         scaled to the 0.0205 m wheel. com_x 0: guess (balanced over the axle).
       ixx, iyy, izz: Webots e-puck diagonal inertia, kg m^2. -->
  <body mass="0.20" radius="0.035" height="0.045" clearance="0.002" com_x="0.0"
        com_height="0.0155" ixx="9.786e-5" iyy="8.643e-5" izz="8.749e-5"/>
  <!-- radius 0.0205: 41 mm O-ring tyre (GCtronic). separation 0.053: hardware spec (Webots 0.052,
         course templates 0.0535): calibrate by rotating in place.
       mass 0.005 each: guess (the prototype of docs/sources.md §2).
       friction 0.7: ARGoS chipmunk e-puck tyre; guess, calibrate.
       max_torque 0.05 N m: not published; the prototype found traction caps usable torque near
         0.013 N m, so any limit in 0.02-0.1 behaves alike; guess.
       max_speed 0.129: 1000 steps/s of a 1000 steps/rev stepper at 0.0205 m radius.
       command_limit 0.12: RM 4.1 clamp on commanded wheel speed.
       drive="contact": the wheels are spheres on the chassis whose floor contacts move at the
         steppers' rim speed (ODE contact motion within the tyre friction): 1.9-2.2x cheaper to
         solve than wheel bodies on motor hinges (drive="hinge", the model validated first) at
         the same sub-step, 3.3x at the sub-steps each needs (100 and 50 ms). Valid
         because the torque limit never binds: its rim force, 0.05 / 0.0205 = 2.4 N, exceeds
         the traction a wheel can get, 0.7 x 0.98 N = 0.69 N, so a blocked robot's tyres slip
         and its steppers keep turning, as with the hinges (docs/physics.md, "Wheel models").
         The hinge model needs physics.step.substep=0.05 (and physics.contact.margin=0.013) to
         meet the spin-rate limit with the same margin: --set those with
         epuck.wheels.drive=hinge.
       integration="ode": a physics sub-step moves the robot as ODE's semi-implicit step
         does, along its heading at the sub-step's start, so the path trails the heading by
         omega x substep / 2 (0.047 rad at 1 rad/s, 100 ms), and turns it by ODE's first-order
         rotation update, short by (omega x substep)^2 / 12 (0.64 % at 2.8 rad/s): 23 mm off the
         kinematic path after the 20 s test drive of tests/epuck. "arc" moves along the exact
         arc's chord and turns exactly (ODE's finite rotation mode); `calibrate motion` writes
         "arc" because its motion model is the exact one. "ode" is kept here so that results
         stay as they were (docs/physics.md, "Arcs in a sub-step"). -->
  <wheels radius="0.0205" separation="0.053" mass="0.005" friction="0.7" max_torque="0.05"
          max_speed="0.129" command_limit="0.12" drive="contact" integration="ode"/>
  <!-- Motors as `habanero calibrate motion` measures them from a tracking log (it writes this
       element; docs/calibration.md). These values are the ideal motors, a placeholder for
       calibration to replace: no source gives them for the e-puck.
       speed_factor 1: ground speed per commanded rim speed (r_eff / r_nominal).
       time_constant 0: first-order lag of each wheel's speed behind its command, s (0: none).
       lateral_slip 0: sideways skid in turns, lateral speed -lateral_slip x v x omega, s
         (contact drive only).
       The abstract profile ignores all three, as the original ARGoS e-puck has none. -->
  <motor speed_factor="1" time_constant="0" lateral_slip="0"/>
  <!-- Frictionless support points under the front and back of the body (the e-puck rests on
       its body edge there; a skid with friction froze the robot in the prototype).
       Positions and radius: guesses. clearance 0.0002: guess; the centre of mass hangs below
       the axle, so a level robot rests on its wheels alone and a skid touches only past
       atan(0.0002 / 0.03) = 0.4 degrees of pitch (braking, bumps); resting skids would add two
       constraint rows per robot to every physics step. -->
  <skids radius="0.004" front_x="0.03" back_x="-0.03" clearance="0.0002"/>
  <!-- IR proximity: 8 rays from the body edge, height 0.033 (Webots), range 0.05 beyond which
       RM 4.1 reads 0. Headings are the angles RM 4.1 reports (docs/original.md §1):
       pi/10.5884, pi/3.5999, pi/2, pi/1.2, pi/0.8571, pi/0.6667, pi/0.5806, pi/0.5247.
       curve="rm41": 298.701 d^2 - 36.8961 d + 1.08212 clipped to [0,1] (RM 4.1);
       curve="table" selects the table below (Webots LUT normalised by its 0 mm value, for
       comparison; linear between points). -->
  <proximity height="0.033" range="0.05" curve="rm41">
    <sensor angle="0.296705"/>
    <sensor angle="0.872665"/>
    <sensor angle="1.570796"/>
    <sensor angle="2.617994"/>
    <sensor angle="3.665439"/>
    <sensor angle="4.712318"/>
    <sensor angle="5.411078"/>
    <sensor angle="5.987456"/>
    <rm41 a="298.701" b="-36.8961" c="1.08212"/>
    <table>
      <point distance="0.000" value="1.0"/>
      <point distance="0.010" value="0.358"/>
      <point distance="0.020" value="0.0938"/>
      <point distance="0.030" value="0.0574"/>
      <point distance="0.040" value="0.0386"/>
      <point distance="0.050" value="0.0293"/>
    </table>
  </proximity>
  <!-- Ground sensors: 3 downward sensors 3 cm ahead, 9 mm apart (RM 4.1, docs/original.md §1).
       RM 4.1 filter: last 5 readings of the 3 sensors; black if more than 10 are below 0.1,
       white if more than 10 are above 0.95, grey otherwise.
       magenta_darkening 0.1: guess. The ground sensors work in the near infrared, where a
       magenta dye (absorbing green) changes reflectance little; the reading over coating of
       coloured fraction x is grey level x (1 - 0.1 x). Calibrate on the real floor. -->
  <ground magenta_darkening="0.1">
    <sensor x="0.03" y="-0.009"/>
    <sensor x="0.03" y="0.0"/>
    <sensor x="0.03" y="0.009"/>
    <filter window="5" majority="10" black="0.1" white="0.95"/>
  </ground>
  <!-- RM 4.1 noise: wheels multiplicative Gaussian sigma 0.05; proximity and ground uniform
       +-0.05 on the normalised reading. `--noise off` disables all three. -->
  <noise wheels="0.05" proximity="0.05" ground="0.05"/>
</epuck>
