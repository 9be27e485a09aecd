# What `frogswim calibrate` fits, to what, and inside which bounds (docs/model.md §7).
# Each bound is [low, high] in SI units, with the reason it is physically plausible for an
# adult male Xenopus laevis (25.5 g, 6.1 cm snout-vent length). docs/calibration.md gives
# the method and the measured residuals.

# The fit shipped in configs/xenopus.yaml, and why (measured by `frogswim calibrate
# --objective least_squares` and `--objective minimax`, reading "decisions"):
shipped:
  objective: minimax
  reason: >-
    The seven targets come from the same text with equal standing, and no setting of the
    five unknowns meets them all (docs/model.md §7), so the fit that keeps every target closest
    is the one to ship: minimax leaves no target off by more than 12.6 %, least squares
    leaves the half-amplitude stroke 15.8 % off. Minimax puts none of the five parameters on
    a bound, so its values are set by the targets, not by the box; least squares puts the
    frontal area on its upper bound. Its foot length, 3.81 cm, agrees with the one the
    paper's measured tip speed implies (2.3 m/s at 60 rad/s: 3.83 cm), a number not used in
    the fit; least squares gives 3.40 cm. Under the default work reading its efficiency map
    peaks at W_r,max and 53 % of V_t,max, where the paper puts the maximum ("maximum
    rotational velocity and ~50% maximum translational velocity", not used in the fit);
    least squares' peaks at 47 rad/s. The published thrust ratios not used in the fit (peak
    negative / peak positive thrust) do not tell the two apart.

# Fitted by `frogswim calibrate`: the morphology the paper does not give.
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
      power strokes of swimming Xenopus last tens of ms; at 40 ms the ankle travels 1.9 cm
      aft at V_t,max, a third of the leg's reach, and above 82 ms the foot would turn
      through more than 180 deg at W_r,max = 60 rad/s (A_r = 2 t_ps W_r / pi <= pi)

# Free as well in `frogswim calibrate --bound`: values the paper gives or docs/model.md fixes,
# released over their plausible range to find the smallest error the equations allow.
# With the forward model's COM velocity only the products m (1 + C_amass) and
# A C_D,body enter the stroke (docs/model.md §4).
bound_parameters:
  body.mass:
    bounds: [0.020, 0.030]
    reason: >-
      the paper's mean of 25.5 g +- about 20 %, the spread of adult males of 6 cm
      snout-vent length (the paper gives only the mean)
  foot.drag_coefficient:
    bounds: [1.1, 2.0]
    reason: the paper's own sensitivity range for the foot's C_D (docs/model.md §3, §6)
  body.drag_coefficient:
    bounds: [0.1, 0.3]
    reason: >-
      a streamlined body of length / width 2-4 at Re ~ 6e4 (1 m/s, 6 cm), on its frontal
      area; 0.14 in docs/model.md §1
  body.added_mass_coefficient:
    bounds: [0.1, 0.5]
    reason: >-
      axial added mass of a prolate spheroid (Lamb): 0.5 for a sphere, 0.21 at length /
      width 2 (the frog's body, docs/model.md §1 takes 0.2), 0.1 at 3.5

# Fitted as well in the lateral reading only.
lateral_parameters:
  stroke.lateral_ratio:
    bounds: [0.0, 1.0]
    reason: the foot's lateral speed is at most about its aft speed

# Fitted as well in the free_foot_drag reading only.
free_foot_drag_parameters:
  foot.drag_coefficient:
    bounds: [1.1, 2.0]
    reason: >-
      the paper's own range; a flat plate broadside to the flow has C_D 1.98 in 2-D flow
      but 1.17 at aspect ratio 1 (Hoerner 1965, Fluid-Dynamic Drag), and the foot is
      about as wide as it is long (docs/model.md §3.1)

# The readings fitted side by side (config overrides of each; `<reading>_parameters` holds
# the parameters a reading frees as well). docs/model.md §3-5 and docs/calibration.md give
# each one's reason.
readings:
  decisions: {}
  body_velocity: {readings: {velocity_reference: body}}
  lateral: {}
  both_feet_full_widths: {readings: {eq1_feet: both_feet, widths: full}}
  work_net: {readings: {work: net}}
  paper_inertia: {leg: {segment_inertia: paper}}
  free_foot_drag: {}
