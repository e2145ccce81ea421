<?xml version="1.0"?>
<!-- The e-puck's UV module (optics::UvModuleModel; docs/sources.md §4): nine down-facing UV LEDs in
     one row across the rear of the robot, numbered 8 6 4 2 1 3 5 7 9 from left (+y) to right
     (-y) seen from above. Mode "thin" lights the central three, "thick" all nine (docs/original.md
     §1: `phe` 1 -> 3 LEDs, 2 -> 9 LEDs).
     Robot frame: x forward, y left, z up, origin on the floor under the wheel axle's midpoint.
     Units: metres, watts; angles in degrees.

     Wavelength, radiant power, beam angle and exact height of the LEDs are not published
     (docs/sources.md §4): every value below is a guess for calibration to replace. The floor data
     identify only the product of the LED irradiance with the floor's per_irradiance
     (models/floor/phormica.xml), so calibrate the power together with that.

     How the power was chosen (pinned by the test "ShippedModuleMatchesThePhormicaTrailPrior"):
     phormica.xml assumes a thick trail is lit at about 20 W/m^2 for 0.3 s when the robot passes
     at 0.1 m/s, i.e. a dose of 6 J/m^2 per pass, which is what its kinetics arithmetic
     (k_uv t ~ 3, 95 % of saturation) rests on. With the beam and height below, one LED's spot is
     about 1 cm across (not 3 cm), so matching the dose puts the peak irradiance near 60 W/m^2:
     the dose per pass (what the kinetics sees while k_uv >> k_th) is kept, the spot is shorter
     and brighter. The shipped power gives 6.0 J/m^2 on the thick trail's centre line (5.9 on the
     thin trail's) and a peak cell irradiance of 58 W/m^2 under the thick footprint.
-->
<uv_module name="uv-ring">
  <!-- pwm 200: the duty cycle the Habanero scenarios set (docs/sources.md §4). Radiant power is
       taken as linear in pwm / 255 (guess: the average LED current of a PWM driver is linear in
       the duty cycle, and UV LED output is close to linear in current). -->
  <driver pwm="200"/>
  <!-- Defaults for every LED (each <led> may override any of them):
       z 0.010: guess. The module's board carries the LEDs on its underside, above the 2 mm of
         ground clearance of the e-puck's base (models/epuck.xml); a 1 cm height keeps the spot
         compact (about 1 cm across).
       half_angle 30: guess, a 60 degree viewing angle (Lambertian order m = 4.82), between the
         narrow 5 mm UV LEDs (15-30 degrees) and bare SMD emitters (120 degrees) on datasheets.
       power 0.0065 W radiant at full PWM (5.1 mW at pwm 200): chosen for the 6 J/m^2
         thick-trail dose above; small 365-405 nm LEDs give a few mW at 20 mA.
       axis "0 0 -1": straight down (the row faces the floor, docs/sources.md §4). -->
  <leds z="0.010" half_angle="30" power="0.0065" axis="0 0 -1">
    <!-- x -0.040: the original simulator's virtual LEDs (docs/sources.md §4), just behind the
         0.035 m body. y: nine LEDs evenly spread between the original's outer virtual LEDs at
         +-0.0312, a pitch of 0.0078 (guess). Listed left to right seen from above. -->
    <led id="8" x="-0.040" y="0.0312"/>
    <led id="6" x="-0.040" y="0.0234"/>
    <led id="4" x="-0.040" y="0.0156"/>
    <led id="2" x="-0.040" y="0.0078"/>
    <led id="1" x="-0.040" y="0.0"/>
    <led id="3" x="-0.040" y="-0.0078"/>
    <led id="5" x="-0.040" y="-0.0156"/>
    <led id="7" x="-0.040" y="-0.0234"/>
    <led id="9" x="-0.040" y="-0.0312"/>
  </leds>
  <!-- docs/sources.md §4: thin lights the central three, thick all nine. -->
  <thin leds="1 2 3"/>
  <thick leds="1 2 3 4 5 6 7 8 9"/>
  <!-- Numerical settings of the traced footprint (optics/uv_footprint.h), not physics:
       supersampling 4: 4 x 4 rays per LED per cell; the cell mean is then within 0.3 % of the
         exact mean for 2-3 mm cells (test "SingleLedMatchesThePointSourceLaw").
       relative_cutoff 3e-3: cells below 3e-3 of an LED's peak I0/h^2 (0.14 W/m^2 here) are
         dropped. Measured (habanero simulate --wheels 0.1,0.1 --uv thick --duration 10, 5 mm
         cells): the visible trail area is 0.09275 m^2 at 1e-3 against 0.09285 at 1e-4 (-0.1 %;
         3e-3: -0.6 %, 1e-2: -2 %); at the shipped 6 mm cells 0.09256 at 1e-3 and 0.09230 at
         3e-3 (-0.3 %; thin trail -1.0 %). The kernel has fewer cells than at 1e-3, and
         the floor update, the costliest part of a laying swarm after the camera, scales with
         them (bench_swarm: floor 9.4 -> 8.3 us per robot-step).
       tilt_step 0.5: tilted kernels are traced per 0.5 degree bin of pitch and roll (a 0.5
         degree tilt moves the LEDs' height by 0.35 mm, 3.5 %).
       max_radius 0.2: a bound on the footprint's extent about each LED (m); it binds only for
         beams tilted towards the horizon.
       cache_size 64: tilted kernels kept (about 25 kB each). -->
  <footprint supersampling="4" relative_cutoff="3e-3" tilt_step="0.5" max_radius="0.2"
             cache_size="64"/>
</uv_module>
