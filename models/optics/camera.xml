<?xml version="1.0"?>
<!-- The e-puck's omnidirectional camera turret (optics::CameraModel, docs/sources.md §5).
     Units: metres, radians, real-image pixels (the robot's 352 x 288 image), 8-bit levels.

     Projection: the real robot converts a blob's pixel radius rho (from the mirror centre, in a
     352 x 288 image where the mirror disc has a 140 px radius) into a floor distance with the
     fit d_cm = alpha * beta^rho. This model takes that fit as the mirror's profile: the pixel at
     radius rho sees, from the optical centre at the mount height h, along the ray that meets the
     floor at d(rho), i.e. theta(rho) = atan(d(rho) / h) from the nadir. Every ray points below
     the horizon (d(140 px) = 2.48 m, 87 deg from the nadir); walls and robots are seen where a
     ray meets them before the floor. Inside rho(4.5 cm) = 33.8 px (20 deg from the nadir; the
     ARGoS model's 70 deg aperture is 90 - 20) the image shows the robot itself and is masked.

     Rendered images are polar: one row per bearing (counter-clockwise, row 0 straight ahead),
     one column per radial step between the self mask and outer_radius. A blob's distance is the
     floor fit at its centroid radius scaled by (h - z) / h, z the height of what shows the colour:
     0 for the pheromone, the LEDs' height for lit blocks. -->
<camera name="epuck-omnidirectional">
  <!-- height 0.122: turret camera height of the ARGoS e-puck model and RM 4.1 (docs/sources.md §1,
       docs/original.md §1). -->
  <mount height="0.122"/>
  <!-- alpha_cm 1.25455, beta 1.03848: the published distance fit of one configuration of the
       real robot's camera software (docs/sources.md §5); mirror_radius 140: its image's mirror disc.
       self_mask_distance 0.045: RM 4.1 uses blobs from 4.5 cm on (docs/original.md §1); the turret
       and body fill the image inside it (guess: the exact edge of the self-image is not
       published). -->
  <projection alpha_cm="1.25455" beta="1.03848" mirror_radius="140" self_mask_distance="0.045"/>
  <!-- Rendering resolution, chosen from bench/bench_camera (per-frame cost and blob errors for
       36-360 bearings and 1-6 px radial steps): 60 bearings (6 deg rows) and 26 radial columns
       of 3.0 px (11 % of the distance per column) is the coarsest sampling that detects
       >= 99.9 % of 4 cm pheromone spots (the thin trail's width), 4 x 12 cm trail pieces and
       3 x 3 cm lit blocks at random places within 30 cm, with bearing errors of 0.9-1.1 deg
       mean, 2.3-2.4 deg p95, and distance errors of 2-3 % mean (7 % for trail pieces at any
       sampling: the image centroid of an extended blob is not its middle on the floor).
       3 cm spots fall between samples 5 % of the time (72 bearings: 3 %, 48: 10 %);
       72 bearings cost ~20 % more, 48 ~17 % less.
       outer_radius 112 px sees the floor out to 0.86 m and an LED band at 0.067 m out to
       0.32 m: every blob the behaviours use (4.5-30 cm). -->
  <sampling bearings="60" radial_bins="26" outer_radius="112"/>
  <!-- The real image, for reading recorded images: 352 x 288 (docs/sources.md §5); centre and the
       direction of the robot's front in the image: guesses (image centre, front up, not
       mirrored) to be measured on a recorded image of a known scene. -->
  <mirror_image width="352" height="288" centre_x="175.5" centre_y="143.5"
                forward_angle="1.5707963" mirrored="false"/>
  <!-- illumination 1, exposure 1: the white coating (reflectance 0.85, models/floor) images
       at level 217, unsaturated as an auto-exposed camera keeps it (guess). led_radiance 1:
       a lit LED saturates its channels (guess: LEDs outshine the floor). -->
  <radiometry illumination="1" exposure="1" led_radiance="1"/>
  <!-- Noise levels: guesses for a small CMOS sensor, to calibrate on recorded images.
       pixel_sigma 2 levels: typical read + shot noise at mid grey. gain_sigma 0.03: frame-to-
       frame auto-exposure jitter. white_balance_sigma 0.01 per channel and frame: the magenta
       window below accepts a 10 % tint (saturation >= 26), and at 0.02 a white floor took that
       tint in 1 frame of 30 (bench_camera, 2000 frames); at 0.01 no false blob on white in 2000
       frames, 0.0015 per frame on a 0.7 grey, 0.03 on 0.55. blur_sigma 0: the optics' blur
       (~1 px, guess) is a third of a radial column at this sampling. -->
  <noise enabled="true" pixel_sigma="2" gain_sigma="0.03" white_balance_sigma="0.01"
         blur_sigma="0"/>
  <!-- HSV windows on OpenCV's 8-bit scale (hue = degrees / 2). The real robots' thresholds are
       not published (docs/sources.md §5): these are guesses centred on the primaries (red 0, yellow
       30, green 60, cyan 90, blue 120, magenta 150), each +-10..15 wide, with hue_min > hue_max
       wrapping through 0.
       LEDs: saturation >= 100 and value >= 100 (a lit LED is bright and saturated, a grey or
       white surface is not). Magenta (the pheromone, hue ~ 153-156 for the coating of
       models/floor/phormica.xml): saturation >= 30. Without noise the threshold matching that
       file's detection green_drop 0.10 would be ~22 (saturation = 1 - G/R = 1 - 10^(-0.84 x)
       for the coating; 26 was the first guess), but the camera's chroma noise raises the
       saturation of near-white pixels (the spread of three noisy channels, ~4 levels at
       pixel_sigma 2, plus white-balance jitter), so a faint trail reads pinker than it is.
       30 is the value at which a thick trail stays detectable (seen in half the frames of a
       second) for 51 s after the UV goes off with the default noise, as the paper observes
       "about 50 s" (test TrailFade; 28 gave 54 s, 32 gave 46 s): a calibration to that one
       observation, to be replaced by the real robots' threshold. Value
       >= 120 (47 % of white): on darker floor the sensor noise alone reaches a 10 % saturation
       with random hues (a 0.4 grey gave a false blob per frame with value >= 40, none with
       120), so pheromone over floor darker than that is not seen (guess). The deepest
       magenta of the coating on white has value 153.
       min_area 10 px^2 (real image): rejects isolated noise pixels of a real image; a 3 cm spot
       at 30 cm covers ~ 17 px^2 (guess). max_area 100000: no upper limit (the whole disc is
       61575 px^2; guess: the real limits are not published).
       height: what shows the colour, metres above the floor: LEDs of the arena blocks at 0.067
       (docs/original.md §5); the pheromone on the floor (0). A magenta LED is read as pheromone. -->
  <blobs connectivity="8">
    <colour name="red" hue_min="170" hue_max="10" saturation_min="100" saturation_max="255"
            value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>
    <colour name="yellow" hue_min="20" hue_max="40" saturation_min="100" saturation_max="255"
            value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>
    <colour name="green" hue_min="45" hue_max="75" saturation_min="100" saturation_max="255"
            value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>
    <colour name="cyan" hue_min="80" hue_max="100" saturation_min="100" saturation_max="255"
            value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>
    <colour name="blue" hue_min="105" hue_max="130" saturation_min="100" saturation_max="255"
            value_min="100" value_max="255" min_area="10" max_area="100000" height="0.067"/>
    <colour name="magenta" hue_min="135" hue_max="168" saturation_min="30" saturation_max="255"
            value_min="120" value_max="255" min_area="10" max_area="100000" height="0"/>
  </blobs>
</camera>
