# What `frogswim calibrate` fits, to what, and inside which bounds (MODEL.md §7).
# Each bound is [low, high] in SI units, with the reason it is physically plausible for an
# adult male Xenopus laevis (25.5 g, 6.1 cm snout-vent length).

parameters:
  foot.base_half_width:
    bounds: [0.001, 0.006]
    reason: the foot is narrow at the ankle (tarsus), 2-12 mm across
  foot.tip_half_width:
    bounds: [0.005, 0.020]
    reason: the spread web at the toe tips is 1-4 cm across
  foot.length:
    bounds: [0.025, 0.045]
    reason: ankle-to-toe-tip length; the measured tip speed 2.3 m/s at 60 rad/s gives 3.8 cm
  body.frontal_area:
    bounds: [2.0e-4, 6.0e-4]
    reason: an ellipse 2.0-3.2 cm wide and 1.3-2.4 cm deep, the flattened pipid body
  stroke.duration:
    bounds: [0.04, 0.082]
    reason: >-
      power strokes of swimming Xenopus last tens of ms; above 82 ms the foot would turn
      through more than 180 deg at W_r,max = 60 rad/s (A_r = 2 t_ps W_r / pi <= pi)

# Fitted as well in the lateral reading only.
lateral_parameters:
  stroke.lateral_ratio:
    bounds: [0.0, 1.0]
    reason: the foot's lateral speed is at most about its aft speed

# The readings of MODEL.md §7 fitted side by side (config overrides of each).
readings:
  decisions: {}
  body_velocity: {readings: {velocity_reference: body}}
  lateral: {}
  both_feet_full_widths: {readings: {eq1_feet: both_feet, widths: full}}
