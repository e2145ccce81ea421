<?xml version="1.0"?>
<!-- The physics profile (the default): ODE e-pucks (models/physics.xml, models/epuck.xml), the
     photochromic floor laid by the UV ring (models/floor/, models/optics/uv-ring.xml) and the
     rendered omnidirectional camera with the perception pipeline (models/optics/camera.xml).
     Those files hold its parameters; this file only names the profile, so that
     `--profile physics|abstract|FILE` selects between model files alike. -->
<profile kind="physics"/>
