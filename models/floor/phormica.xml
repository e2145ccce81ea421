<?xml version="1.0"?>
<!-- Phormica floor (photochromic::PhotochromicMaterial): acrylic binder with 20 % w/w
     photochromic pigment that turns magenta under UV and fades back to white "in about 50 s"
     (Habanero paper, Methods; docs/sources.md §3). No measured kinetics of this coating is
     published, so every constant below is a guess chosen to reproduce that one observation;
     calibration (habanero calibrate photochromic) must replace them.
     Units: seconds, metres, joules, kelvin.

     Kinetics per population p (fast, slow), x_p coloured, c_p colourable (fractions of pigment):
       dx_p/dt = k_uv (c_p - x_p) - k_p x_p,   k_uv = per_irradiance * E,   c_p = share_p.

     How the priors were chosen (the arithmetic the test "default material fades in 50 s" pins):
     * Assumed thick trail: a floor point passes under the 9-LED row of a robot moving at
       0.1 m/s; the lit spot is about 3 cm long along the track, so it is lit for 0.3 s, at a
       guessed irradiance E = 20 W/m^2 (LED power and beam are unpublished, docs/sources.md §4).
     * per_irradiance 0.5 m^2/J gives k_uv = 10 /s, (k_uv + k_p) 0.3 s ~ 3, so the trail reaches
       95 % of the photostationary state x_pss,p = share_p k_uv / (k_uv + k_p):
         fast: 0.6 * 10/10.2   = 0.5882 -> 0.5607 after 0.3 s,
         slow: 0.4 * 10/10.042 = 0.3983 -> 0.3787 after 0.3 s,   x(0) = 0.939.
     * Detection: the camera sees magenta while the green reflectance is more than 10 % below
       white's: 1 - 10^(-2 * 0.5 * x) > 0.10  <=>  x > -log10(0.9) / (2 * 0.5) = 0.04576.
     * Dark fading: x(t) = 0.5607 e^(-0.2 t) + 0.3787 e^(-0.042 t). The fast part is 2.5e-5 by
       50 s, so the trail disappears when 0.3787 e^(-0.042 t) = 0.04576:
         t = ln(0.3787 / 0.04576) / 0.042 = 50.3 s   (a fully saturated cell: 51.5 s).
       The fast population makes the trail pale quickly (x = 0.32 after 10 s), the slow one sets
       the 50 s lifetime.
-->
<material name="phormica">
  <!-- per_irradiance: guess, from the trail arithmetic above. A molecular estimate for a
       spirooxazine at 365 nm (epsilon ~ 1e4 /M/cm -> sigma ~ 4e-21 m^2, quantum yield ~ 0.5,
       1.8e18 photons/J) gives ~ 3.5e-3 m^2/J, which would need ~ 3 kW/m^2 (plausible for focused
       LEDs) for the same trail. Only the product per_irradiance * E is identifiable from floor
       data: calibrate it together with the LED power. -->
  <colouring per_irradiance="0.5"/>
  <!-- Bi-exponential fading of photochromes in polymer (docs/sources.md §3). fast_share 0.6,
       fast_rate 0.2 /s (5 s lifetime): guesses. slow_rate 0.042 /s (24 s lifetime): chosen for
       the 50 s trail lifetime above. -->
  <fading fast_share="0.6" fast_rate="0.2" slow_rate="0.042"/>
  <!-- Activation energy: 80 kJ/mol, inside the 66-85 kJ/mol reported for spirooxazines in
       polymer films (docs/sources.md §3), i.e. rates x2.85 per 10 K near room temperature. Disabled:
       the rates above are taken to hold at the lab's temperature, 25 C (guess). -->
  <arrhenius enabled="false" fast_activation_energy="80000" slow_activation_energy="80000"
             reference_temperature="298.15" temperature="298.15"/>
  <!-- Fatigue: 0 (disabled). Spirooxazines lose colourability only over thousands of cycles;
       with no data a non-zero guess would only add an untested drift. -->
  <fatigue per_conversion="0"/>
  <appearance>
    <!-- White acrylic coating: diffuse reflectance 0.85 in every channel (guess; white paints
         reflect 0.8-0.9). -->
    <white r="0.85" g="0.85" b="0.85"/>
    <!-- Single-pass optical density of the fully coloured coating. Magenta absorbs green most;
         g 0.5 makes a fresh trail (x = 0.94) reflect 11.5 % of white in green, a deep magenta.
         r 0.08, b 0.12: the absorption band's tails (guesses). -->
    <density r="0.08" g="0.5" b="0.12"/>
  </appearance>
  <!-- Camera side: magenta is seen where green is more than 10 % below white (guess; the real
       robots' magenta HSV thresholds are not published, docs/sources.md §5). -->
  <detection green_drop="0.10"/>
</material>
