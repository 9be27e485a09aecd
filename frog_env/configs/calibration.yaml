# What `frogswim calibrate` fits, to what, and inside which bounds (docs/model.md §7).
# Each bound is [low, high] in SI units, with the reason it is physically plausible for an
# adult male Xenopus laevis (25.5 g, 6.1 cm snout-vent length). docs/calibration.md gives
# the method and the measured residuals.

# The fit shipped in configs/xenopus.yaml, and why: the candidate (target set, objective,
# reading) that best predicts the published rows it was not fitted to, by leave-one-row-out
# cross-validation over every published number (`frogswim calibrate --cross-validate
# --workers 2 --out frog_env/data/calibration_fits.json`; the whole table in
# docs/calibration.md). Score: the mean over the 20 comparable rows of each row's
# out-of-sample error in tolerance units.
shipped:
  targets: all
  objective: least_squares
  reading: body_velocity
  score: {mean_error: 0.817, rms_error: 1.106, reproduced: 12, groups: 20}
  reason: >-
    Least squares to every published number under the body-point velocity reading predicts
    the rows it did not see best of the 32 candidates: mean out-of-sample error 0.817
    tolerance units and 12 of 20 rows reproduced out of sample, against 0.984 and 11 for
    least squares to the seven targets under the same reading, and 1.108 and 12 for least
    squares to every number under docs/model.md's decisions (minimax to the seven targets
    under the decisions: 1.320 and 8). Minimax does worse out of sample than least squares
    for 14 of the 16 target sets and readings: it spends the fit on equalising its worst
    rows (docs/calibration.md), which pulls every other row.
    Chosen again without each row in turn, the same candidate wins 20 of 20 times.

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
# the parameters a reading frees as well). docs/model.md §7.1 gives each one's reason.
# `decisions` sets every switch to docs/model.md's decision, and each other reading is
# decisions with its own switches over them, whatever the configuration fitted holds.
readings:
  decisions:
    readings:
      velocity_reference: com
      eq1_feet: per_foot
      widths: half
      rotational_added_mass: paper
      work: absolute
    leg: {segment_inertia: textbook}
  body_velocity: {readings: {velocity_reference: body}}
  lateral: {}
  both_feet_full_widths: {readings: {eq1_feet: both_feet, widths: full}}
  strip_added_mass: {readings: {rotational_added_mass: strip}}
  work_net: {readings: {work: net}}
  paper_inertia: {leg: {segment_inertia: paper}}
  free_foot_drag: {}
