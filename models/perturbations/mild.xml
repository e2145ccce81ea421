<?xml version="1.0"?>
<!-- A mild pseudo-reality ensemble: how much a real arena of e-pucks on a photochromic floor
     may plausibly differ from the nominal models (docs/perturbations.md). Every width below is
     a guess, stated as such, for calibration to replace: `calibrate` reports the standard
     errors of the parameters it fits (docs/calibration.md), which are the widths to use. -->
<perturbations>
  <!-- (No wheel radius: the robot converts commanded speeds with its own radius, so a
       different radius changes its shape, not how fast it drives. docs/perturbations.md.) -->
  <!-- Tyre-floor friction of a coated floor varies with dust and wear: +/- 20 % (a guess). -->
  <perturb path="epuck.wheels.friction" distribution="uniform" low="0.8" high="1.2" apply="scale"/>
  <!-- Battery and extension boards change the mass by a few percent (a guess). -->
  <perturb path="epuck.body.mass" distribution="normal" mean="1" sd="0.03" apply="scale"
           min="0.9" max="1.1"/>
  <!-- Actuator and sensor noise levels: a factor spread log-normally, sigma 0.3 (a guess);
       the sensors' per robot (each e-puck its own), the wheels' per arena (the floor). -->
  <perturb path="epuck.noise.wheels" distribution="lognormal" mu="0" sigma="0.3" apply="scale"/>
  <perturb path="epuck.noise.proximity" distribution="lognormal" mu="0" sigma="0.3" apply="scale"
           scope="robot"/>
  <perturb path="epuck.noise.ground" distribution="lognormal" mu="0" sigma="0.3" apply="scale"
           scope="robot"/>
  <!-- Photochromic kinetics: batches of coating and room temperature change the rates; the
       fit of models/floor/phormica.xml leaves them uncertain by tens of percent (a guess). -->
  <perturb path="material.colouring.per_irradiance" distribution="lognormal" mu="0" sigma="0.2"
           apply="scale"/>
  <perturb path="material.fading.fast_rate" distribution="lognormal" mu="0" sigma="0.2"
           apply="scale"/>
  <perturb path="material.fading.slow_rate" distribution="lognormal" mu="0" sigma="0.2"
           apply="scale"/>
  <!-- UV LED output: binning and ageing of the LEDs, +/- 10 % (a guess). -->
  <perturb path="uv_module.leds.power" distribution="uniform" low="0.9" high="1.1" apply="scale"/>
  <!-- Camera sensor noise: between half and twice the nominal read noise (a guess). -->
  <perturb path="camera.noise.pixel_sigma" distribution="uniform" low="0.5" high="2" apply="scale"/>
  <!-- The abstract profile's pheromone: the original's 40 s timer is a rounded figure for the
       50 s fading of the paper's coating; 35-50 s (a guess). -->
  <perturb path="profile.pheromone.timer" distribution="choice" values="350,400,450,500"/>
</perturbations>
