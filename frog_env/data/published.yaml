# Every simulation result that Richards (2008, J. Exp. Biol. 211:3181-3194) prints, row by
# row as docs/model.md's specification lists them: T1-T7 the calibration targets (its §7),
# V1-V14 the rest of the paper's results (its §9). Read by frog_env.research.published,
# which checks every key; `frogswim validate` sets each number beside the model's.
#
# A row is one statement of the paper; it holds one or more numbers. Each number has:
#   observable  what the model computes for it (frog_env.research.predictions.OBSERVABLES)
#   claim       value: the paper prints `paper`; at_least / at_most: the paper's words
#               bound the value by `paper`; range: the paper gives [low, high]
#   paper       the printed value (a [low, high] pair for a range), in `unit`
#   tolerance   relative: 15 % of the printed value; points: 5 percentage points
#   words       how the paper's words became the claim, where they are not a number
#   repeats     the rows whose printed numbers this one follows from (T2's 45 % of max is
#               its 0.54 m/s over T1's 1.2 m/s): judged like any other, but not fitted, as
#               fitting it would count those numbers twice
# A row whose `reproducible` is false has no numbers, only the reason. T1-T7 have no
# `quote`: the specification's §7 gives their values and conditions, not the paper's
# sentences (`where` says so).

rows:
  T1:
    quantity: peak stroke velocity at V_t = 0.8 m/s, W_r = 60 rad/s (the map's maximum)
    where: the paper's sweep (docs/model.md §7)
    numbers:
      - {observable: peak_velocity.both_maximal, claim: value, paper: 1.2, unit: m/s, tolerance: relative}
  T2:
    quantity: peak stroke velocity, pure rotation (V_t = 0, W_r = 60 rad/s), and its % of the map's maximum
    where: the paper's sweep (docs/model.md §7)
    numbers:
      - {observable: peak_velocity.pure_rotation, claim: value, paper: 0.54, unit: m/s, tolerance: relative}
      - {observable: peak_velocity_pct_of_max.pure_rotation, claim: value, paper: 45.0, unit: "%", tolerance: points,
         repeats: [T1, T2], words: "the paper's own share, printed beside the velocity: 0.54 / 1.2 m/s"}
  T3:
    quantity: peak stroke velocity, pure translation (V_t = 0.8 m/s, W_r = 0), and its % of the map's maximum
    where: the paper's sweep (docs/model.md §7)
    numbers:
      - {observable: peak_velocity.pure_translation, claim: value, paper: 0.38, unit: m/s, tolerance: relative}
      - {observable: peak_velocity_pct_of_max.pure_translation, claim: value, paper: 31.0, unit: "%", tolerance: points,
         repeats: [T1, T3], words: "the paper's own share, printed beside the velocity: 0.38 / 1.2 m/s (31.7 %, printed 31)"}
  T4:
    quantity: peak stroke velocity at 50 % of both maxima, % of the map's maximum
    where: the paper's sweep (docs/model.md §7)
    numbers:
      - {observable: peak_velocity_pct_of_max.half_both, claim: value, paper: 35.0, unit: "%", tolerance: points}
  T5:
    quantity: percentage deceleration, pure rotation
    where: the paper's sweep (docs/model.md §7)
    numbers:
      - {observable: deceleration_pct.pure_rotation, claim: value, paper: 32.0, unit: "%", tolerance: points}
  T6:
    quantity: percentage deceleration, 50 % of both maxima
    where: the paper's sweep (docs/model.md §7)
    numbers:
      - {observable: deceleration_pct.half_both, claim: value, paper: 45.0, unit: "%", tolerance: points}
  T7:
    quantity: percentage deceleration, pure translation
    where: the paper's sweep (docs/model.md §7)
    numbers:
      - {observable: deceleration_pct.pure_translation, claim: value, paper: 62.0, unit: "%", tolerance: points}

  V1:
    quantity: peak thrust, pure rotation / pure translation
    quote: >-
      peak thrust was higher in the pure rotational vs translational simulation (0.83 vs
      0.50 N, respectively)
    numbers:
      - {observable: peak_thrust.pure_rotation, claim: value, paper: 0.83, unit: N, tolerance: relative}
      - {observable: peak_thrust.pure_translation, claim: value, paper: 0.50, unit: N, tolerance: relative}
  V2:
    quantity: peak negative / peak positive thrust, pure translation / pure rotation
    quote: >-
      Pure translational foot motion caused greater negative thrust (70% of peak positive
      thrust) compared with pure rotational simulation (35% peak positive thrust)
    numbers:
      - {observable: negative_to_positive_thrust_pct.pure_translation, claim: value, paper: 70.0, unit: "%", tolerance: points}
      - {observable: negative_to_positive_thrust_pct.pure_rotation, claim: value, paper: 35.0, unit: "%", tolerance: points}
  V3:
    quantity: peak positive / peak negative thrust at trans:rot 0:1, 1:1, 1:0
    quote: >-
      the ratio of peak positive thrust to peak negative thrust decreased from 2.9 to 2.0 to
      1.5 as the ratio of translational to rotational velocity was increased from 0:1 to 1:1
      to 1:0
    numbers:
      - {observable: positive_to_negative_thrust.pure_rotation, claim: value, paper: 2.9, unit: "1", tolerance: relative}
      - {observable: positive_to_negative_thrust.half_both, claim: value, paper: 2.0, unit: "1", tolerance: relative,
         words: "1:1 read as the 50 %-of-both stroke, the middle stroke of the paper's Fig. 5 and of T4-T7"}
      - {observable: positive_to_negative_thrust.pure_translation, claim: value, paper: 1.5, unit: "1", tolerance: relative}
  V4:
    quantity: peak added-mass thrust / peak drag thrust, pure translation / pure rotation
    quote: >-
      a peak added mass to peak drag thrust ratio of 1.7, as opposed to a ratio of 0.5 in the
      pure rotational case
    numbers:
      - {observable: added_mass_to_drag_peak_magnitude.pure_translation, claim: value, paper: 1.7, unit: "1", tolerance: relative,
         words: "each peak read as the thrust's largest excursion either way (docs/model.md §7): the added-mass thrust swings both ways, and the paper writes 'peak positive' or 'peak negative' where it means one sign (V2, V3); the positive peaks are listed beside it"}
      - {observable: added_mass_to_drag_peak_magnitude.pure_rotation, claim: value, paper: 0.5, unit: "1", tolerance: relative}
  V5:
    quantity: time of peak thrust, pure translation / pure rotation, fraction of the stroke
    quote: a corresponding shift in the timing of peak thrust from 0.33 to 0.36s
    numbers:
      - {observable: peak_thrust_time_frac.pure_translation, claim: value, paper: 0.33, unit: "1", tolerance: relative,
         words: "printed in s but below 1: fractions of t_ps (docs/model.md §7 decision)"}
      - {observable: peak_thrust_time_frac.pure_rotation, claim: value, paper: 0.36, unit: "1", tolerance: relative}
  V6:
    quantity: sign of the thrust impulse over the stroke's halves
    quote: >-
      the thrust impulse was positive for the first half of the stroke and negative for the
      second half
    numbers:
      - {observable: positive_then_negative_impulse_pct.map, claim: value, paper: 100.0, unit: "%", tolerance: points,
         words: "in every simulation: the share of the map's strokes (all but the one without foot motion) whose impulse is positive, then negative"}
  V7:
    quantity: glide velocity, pure translation / pure rotation, % of the glide map's maximum
    quote: >-
      pure translational velocity produced a glide velocity of only 15% maximum compared with
      44% maximum with pure rotational velocity
    numbers:
      - {observable: glide_velocity_pct_of_max.pure_translation, claim: value, paper: 15.0, unit: "%", tolerance: points}
      - {observable: glide_velocity_pct_of_max.pure_rotation, claim: value, paper: 44.0, unit: "%", tolerance: points}
  V8:
    quantity: share of the variation explained by rotational velocity (PLS), peak / glide velocity
    quote: >-
      60% of the variation in peak stroke velocity ... was modulated by changes in rotational
      velocity alone; 76% of the variation in glide velocity
    numbers:
      - {observable: rotational_share_pct.peak_velocity, claim: value, paper: 60.0, unit: "%", tolerance: points}
      - {observable: rotational_share_pct.glide_velocity, claim: value, paper: 76.0, unit: "%", tolerance: points}
  V9:
    quantity: rotational PLS share of COM work; of joint work
    quote: >-
      Variation in COM work ... was slightly more sensitive to changes in rotational
      (explaining 61% of variation in joint work) than translational foot velocity. However,
      translational and rotational foot velocity had nearly the same effect on simulated
      joint work.
    numbers:
      - {observable: rotational_share_pct.com_work, claim: value, paper: 61.0, unit: "%", tolerance: points,
         words: "the sentence names COM work and joint work for the same 61 %: read as COM work's, which it is about"}
      - {observable: rotational_share_pct.joint_work, claim: value, paper: 50.0, unit: "%", tolerance: points,
         words: "nearly the same effect: an even split, 50 %"}
  V10:
    quantity: the efficiency map
    quote: >-
      almost entirely a function of rotational velocity, with maximal efficiency predicted for
      strokes with maximum rotational velocity and ~50% maximum translational velocity
    numbers:
      - {observable: rotational_share_pct.efficiency, claim: at_least, paper: 95.0, unit: "%", tolerance: points,
         words: "almost entirely: a rotational share of at least 95 %"}
      - {observable: max_location_translation_pct.efficiency, claim: value, paper: 50.0, unit: "% of V_t,max", tolerance: points,
         words: "~50% maximum translational velocity: V_t of the map's maximum, 50 % of V_t,max"}
      - {observable: max_location_rotation_pct.efficiency, claim: value, paper: 100.0, unit: "% of W_r,max", tolerance: points,
         words: "maximum rotational velocity: W_r of the map's maximum, W_r,max"}
  V11:
    quantity: the deceleration map
    quote: >-
      percentage deceleration was mainly dependent on rotational velocity, with the highest
      values predicted for simulations lacking rotational foot motion; largely independent of
      translational velocity
    numbers:
      - {observable: rotational_share_pct.deceleration_pct, claim: at_least, paper: 75.0, unit: "%", tolerance: points,
         words: "mainly dependent on rotational velocity and largely independent of translational velocity: a rotational share of at least 75 %"}
      - {observable: max_location_rotation_pct.deceleration_pct, claim: value, paper: 0.0, unit: "% of W_r,max", tolerance: points,
         words: "highest values for simulations lacking rotational foot motion: W_r of the map's maximum, 0"}
  V12:
    quantity: "C_D sensitivity: 500 runs, foot C_D uniform in 1.1-2.0"
    quote: negligible (<2%) variation in the net drag produced during the stroke
    numbers:
      - {observable: drag_coefficient_cv_pct.impulse_drag, claim: at_most, paper: 2.0, unit: "%", tolerance: points,
         words: "net drag read as the impulse of the feet's drag-based thrust (docs/model.md §6); the stroke is not named, so the least variable of the four named strokes; every other reading is listed beside it"}
  V13:
    quantity: model vs live frogs, six strokes from rest of frog 1, measured kinematics
    quote: >-
      error from -2 +- 6 % early to -16 +- 18 % late in the stroke; the model underestimates
    reproducible: false
    reason: >-
      it compares the model driven by each measured stroke's foot kinematics with that
      stroke's measured body velocity over time, and the paper publishes neither time series
      (only Table 1's per-frog means and s.d. of peak velocities and phase), so there is
      nothing to drive the model with or to compare it against
  V14:
    quantity: observed ranges over 23 live strokes (inverse model on measured kinematics)
    quote: >-
      peak thrust 0.09-0.69 N at 0.28-1.2 m/s; rotational impulse 6.1-29.3 N ms,
      translational -7.0 to 4.1 N ms
    numbers:
      - {observable: frogs.peak_thrust, claim: range, paper: [0.09, 0.69], unit: N, tolerance: relative,
         words: "an order-of-magnitude check: the model's strokes at each frog's mean kinematics (Table 1, from rest) lie in the live range"}
      - {observable: frogs.peak_velocity, claim: range, paper: [0.28, 1.2], unit: m/s, tolerance: relative}
      - {observable: frogs.impulse_rotational, claim: range, paper: [6.1, 29.3], unit: N ms, tolerance: relative}
      - {observable: frogs.impulse_translational, claim: range, paper: [-7.0, 4.1], unit: N ms, tolerance: relative}
