<?xml version="1.0"?>
<!-- The physics profile (the default): ODE e-pucks (models/physics.xml, models/epuck.xml), the
     photochromic floor laid by the UV ring (models/floor/, models/optics/uv-ring.xml) and the
     rendered omnidirectional camera with the perception pipeline (models/optics/camera.xml).
     Those files hold its parameters; this file only names the profile, so that
     `--profile physics|abstract|FILE` selects between model files alike. -->
<profile kind="physics">
  <!-- Semantics of the control software's modules (automode/modules.h): this project's reading
       of the paper ("revised"; Go-to-/Avoid-Pheromone steer by the pheromone's magenta). The
       abstract profile runs the original code's ("original", "cyan"); set these to compare
       the two models with the same control software semantics. -->
  <modules waggle="revised" pheromone_behaviours="magenta" exploration="revised"
           goto_without_target="revised"/>
</profile>
