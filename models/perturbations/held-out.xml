<?xml version="1.0"?>
<!-- A held-out pseudo-reality ensemble (docs/noise-injection.md): parameters that mild.xml does
     not vary, for assessing designs made with noise injection from mild.xml on perturbations
     they never saw. Every width is a guess, stated as such, for calibration to replace. -->
<perturbations>
  <!-- Trail width: the UV footprint of a real ring differs from the nominal disc by a few
       millimetres (a guess). Abstract profile. -->
  <perturb path="profile.pheromone.thin_radius" distribution="uniform" low="0.8" high="1.2"
           apply="scale"/>
  <perturb path="profile.pheromone.thick_radius" distribution="uniform" low="0.8" high="1.2"
           apply="scale"/>
  <!-- How far the turret sees blobs: lighting and lens vary between arenas, +/- 15 % (a
       guess). Abstract profile. -->
  <perturb path="profile.camera.range" distribution="uniform" low="0.85" high="1.15" apply="scale"/>
  <!-- IR proximity range: sensor ageing and ambient light, +/- 20 % per robot (a guess). -->
  <perturb path="epuck.proximity.range" distribution="uniform" low="0.8" high="1.2" apply="scale"
           scope="robot"/>
  <!-- The clamp on commanded wheel speed: firmware and battery differences between robots,
       -8 % to 0 (a guess). -->
  <perturb path="epuck.wheels.command_limit" distribution="uniform" low="0.92" high="1.0"
           apply="scale" scope="robot"/>
  <!-- Physics profile: the coating's fading and the LEDs' power, wider than mild.xml's. -->
  <perturb path="material.fading.slow_rate" distribution="lognormal" mu="0" sigma="0.3"
           apply="scale"/>
  <perturb path="uv_module.leds.power" distribution="uniform" low="0.8" high="1.2" apply="scale"/>
</perturbations>
