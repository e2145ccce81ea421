<?xml version="1.0"?>
<!-- The `abstract` fidelity profile: the ORIGINAL ARGoS abstraction of the Habanero
     experiments, kept to compare against the physics profile in reality-gap studies
     (sim/abstract_sim.h). Units: metres, seconds, control steps. Sources: the original
     stack's code (ARGoS3 3.0.0-beta48, argos3-epuck sim_habanero, Phormica, the Habanero loop
     functions; revisions and what each value reproduces in docs/argos.md). Sensor angles, the
     proximity curve, the ground sensors and their filter, and the noise levels are not
     repeated here: they come from epuck.xml. -->
<profile kind="abstract">
  <!-- radius 0.035, wheel_separation 0.053, height 0.076: the geometry of the original
       simulator's e-puck (argos3-epuck's CEPuckEntity). -->
  <robot radius="0.035" wheel_separation="0.053" height="0.076"/>
  <!-- Bounded acceleration of the original's dynamics2d e-puck, measured from its poses
       (exploration-thick, DECISION MAKING, seeds 1-10, docs/argos.md): a robot that starts to
       turn coasts 2.59 mm, one that starts forward after a turn falls 2.65 mm short of 12 mm
       (v^2 / 2a, v = 0.12 m/s: a = 2.7 m/s^2); the first and last steps of a turn fall 0.048 and
       0.046 rad short of 0.453 (w^2 / 2 alpha, w = 4.53 rad/s: alpha = 214 rad/s^2). With it,
       those steps agree (2.99 mm, 9.23 mm, 0.393 and 0.048 rad). A robot held back by a contact
       keeps only the speed it achieved along its heading (the original's contacts stop the
       body). Against ARGoS3 on seeds 1-40 (docs/argos.md, "Another 20 seeds") it brings five
       STOP controllers from 3-8 % low to within 2 % and passes 135 of 136 Mann-Whitney tests
       against 128 without; on the tables' seeds 1-20, 127 of 136 medians within tolerance
       against 131 without. Off by default (a decision, docs/argos.md);
       --set profile.dynamics.enabled=true turns it on. -->
  <dynamics enabled="false" linear_acceleration="2.7" angular_acceleration="214"/>
  <!-- Proximity rays as argos3-epuck's sensor ring casts them: 8 rays evenly spaced from
       pi/16 (11.25 degrees) in steps of pi/4, starting 0.036 m from the centre (body radius +
       1 mm), 0.05 m long; the controller is told RM 4.1's angles (epuck.xml) all the same, as
       in the original, so the vector it sums is slightly skewed to the left. -->
  <proximity ring_radius="0.036" ring_start="0.19634954084936207"/>
  <!-- Start poses: stream="argos" starts every robot where ARGoS3 starts it for the run's seed
       (world/argos_start.h): the scenario files' <distribute> (uniform in [-1, 1]^2, 100
       trials a robot), then the loop functions' formula for the mission, with ARGoS3's
       generators. generators_before 0, generators_per_trial 6: counted on the reference build
       (the loop functions' generator is the 50th the seeder makes when <distribute> needs one
       trial a robot, 6 more per extra trial: the first is the simulator's, then 6 for every
       e-puck it creates); test ArgosStart.MatchesTheOriginalSeedForSeed
       compares 20 seeds of the four missions with the poses the original printed
       (tests/data/argos/start/poses.csv). stream="habanero": this project's own draw. -->
  <start stream="argos" distribute_half="1" distribute_max_trials="100" generators_before="0"
         generators_per_trial="6" generators_after="0"/>
  <!-- control 0.1 s: RM 4.1 control step (10 per second); the pheromone timer counts these. -->
  <step control="0.1"/>
  <!-- Overlaps of circles (robots) with rectangles (blocks) and circles (cylinders) are
       resolved by moving the robots apart, sweeping the contacts up to `iterations` times
       (Gauss-Seidel), stopping early once nothing overlaps. iterations 16: guess, measured:
       8 robots jammed into an octagon corner at full speed keep every overlap below 0.2 mm
       (8 sweeps left 1.4 mm); 20 robots need about 32. margin 0.035 m: pairs and obstacles
       closer than touching plus this, after the move, are the contacts swept (guess: 3 steps
       of motion at 0.12 m/s). tolerance 0.001 m: an overlap left above this counts as a
       warning (guess, the physics profile's penetration scale). pushing="blocked": a robot
       driving into another is stopped rather than shoving it (each robot of a pair takes the
       share of the correction it moved toward the other; argos3-epuck's dynamics2d e-puck is
       driven by velocity constraints whose maximum force, 1.5 N, equals the force that holds a
       standing robot in place); "shared": equal shares. -->
  <!-- wall_friction: Coulomb friction of robots against boxes and cylinders (0: they slide
       freely along them). ARGoS3's chipmunk uses 0.7, but here 0.7 moved the comparison away
       from the original (DECISION MAKING exploration-thick 0.81 -> 0.73 of its median; 128 of
       136 medians within tolerance against 131, docs/argos.md), so it stays 0. -->
  <collisions iterations="16" margin="0.035" tolerance="0.001" pushing="blocked"
              wall_friction="0"/>
  <!-- The original's virtual floor LEDs at 3 cm pitch (the Phormica floor): where the arena
       file gives their grid (<pheromone_grid>, the octagon's: the original's 38 x 54 LEDs),
       those cells, else a grid over the arena's floor extent. Each tick every cell whose centre
       lies within thin_radius (3 UV LEDs) or thick_radius (9 UV LEDs) of the robot CENTRE is
       set to timer = 400 ticks (40 s at 0.1 s) and shows magenta until the timer runs out:
       binary, no dose, no fade. stamp_from_step 2: the original lays nothing on the first
       control step (its loop functions clear the robots' UV state at clock 1). -->
  <pheromone pitch="0.03" timer="400" thin_radius="0.02" thick_radius="0.045"
             stamp_from_step="2"/>
  <!-- Omnidirectional camera oracle: every magenta cell and every lit LED within `range`
       (horizontal distance from the robot centre) is a blob, exact, no pixels, no noise, as the
       e-puck plug-in's camera sensor reports them. range 0.335: the floor radius the ARGoS
       turret sees from 0.122 m with a 70 degree aperture (0.122 tan 70 = 0.335; ARGoS tests a
       square of that half side, which differs only beyond the modules' 0.30 m window). The same
       horizontal range is used for LEDs. occlusion="heights": as ARGoS's dynamics2d engine, a
       body hides a target when the line from the camera (height 0.122 m above the robot
       centre: the plug-in's omnidirectional camera offset) to the target enters the body's
       outline at a height within the body (robots 0.076 m: the plug-in's e-puck body height;
       boxes and cylinders their own); floor cells (height 0) can be hidden too.
       "plane": an LED is hidden by any body the 2D segment crosses, cells never. -->
  <camera range="0.335" height="0.122" occlusion="heights"/>
  <!-- LEDs of a lit block: 2 coloured LEDs facing inward, a quarter of the block's length
       either side of its middle (+-0.0625 m on a 0.25 m wall block, as the original scenario
       files place them, 0.067 m high), here on the face toward the floor's centre (the
       original: 2.5 mm in front of it).
       along: fraction of the block's long side, 0 = middle, +-0.5 = ends. -->
  <leds>
    <led along="-0.25"/>
    <led along="0.25"/>
  </leds>
  <!-- Semantics of the control software's modules (automode/modules.h). This profile is the
       original stack, so it runs them as the original AutoMoDe-Habanero code does (the public
       fork the ARGoS3 reference tables of tests/data/argos/ were recorded with; docs/argos.md):
       waggle: spins one way for ever; pheromone_behaviours: Go-to-/Avoid-Pheromone steer by
       cyan (the fork's colour table maps id 6 to cyan in simulation, so they never see a
       target); exploration: the original's stepping (forward on the detection step, at least
       one turning step); goto_without_target: steer along (vel, 0) - 6 prox when no target is
       in view. "revised" / "magenta" give this project's reading, as the physics profile. -->
  <modules waggle="original" pheromone_behaviours="cyan" exploration="original"
           goto_without_target="original"/>
</profile>
