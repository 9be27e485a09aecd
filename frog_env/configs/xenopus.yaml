# Adult male Xenopus laevis, the frog of Richards (2008) J. Exp. Biol. 211:3181-3194.
# SI units. docs/model.md (the project's specification) gives the equations each value enters.
# A user file may override any subset of these keys; it is merged over this one.

fluid:
  density: 1000.0              # fresh water, docs/model.md §3

body:
  mass: 0.0255                 # 25.5 g, mean adult male (docs/model.md §1.1)
  length: 0.061                # 6.1 cm snout-vent length, likewise
  # Calibrated (configs/calibration.yaml's shipped fit: least squares to every number the
  # paper prints, reading body_velocity, chosen by cross-validation; docs/calibration.md):
  # 2.07 cm^2, e.g. an ellipse of 2.0 x 1.32 cm, near the box's lower end (2 cm^2).
  frontal_area: 2.07223e-4
  drag_coefficient: 0.14       # C_D,body (docs/model.md §1.1)
  added_mass_coefficient: 0.2  # C_amass (docs/model.md §1.1)

foot:
  # Half-widths (mid-axis to edge, docs/model.md §1.3 decision) of the webbed foot, and its length:
  # calibrated (the shipped fit, as frontal_area). A 2.1 mm wide heel, a 3.1 cm web at the toe
  # tips and 3.2 cm of foot (the measured tip speed 2.3 m/s at 60 rad/s would give 3.83 cm).
  base_half_width: 0.00107153
  tip_half_width: 0.0152893
  length: 0.0318069
  drag_coefficient: 2.0        # C_D of a flat plate, top of the paper's 1.1-2.0 range

stroke:
  # Calibrated (the shipped fit): 48.8 ms. At V_t,max the amplitude A_t = 2 t V_t / pi is
  # 2.5 cm, and at W_r,max A_r = 2 t W_r / pi is 107 deg; within the stroke the foot
  # travels and turns tanh(pi/2) = 0.92 of them, 2.3 cm aft and 98 deg.
  duration: 0.0487786
  max_translational_velocity: 0.8   # V_t,max, the largest measured in live frogs (docs/model.md §2.6)
  max_rotational_velocity: 60.0     # W_r,max, likewise
  lateral_ratio: 0.0                # lambda = v_l / v_t (docs/model.md §2.5 decision: 0, as the paper)

leg:
  # Both legs with feet are about 11 % of body mass (docs/model.md §1.2): 2.8 g, 1.4 g a leg, split
  # thigh : shank : foot = 0.8 : 0.4 : 0.2 g (the thigh carries most of the muscle).
  # Segment lengths: each about 0.43 of the 6.1 cm snout-vent length (an estimate from
  # Xenopus body proportions); radii from the masses at a tissue density of 1050 kg/m^3.
  thigh_length: 0.026
  thigh_radius: 0.0030
  thigh_mass: 0.0008
  shank_length: 0.026
  shank_radius: 0.0022
  shank_mass: 0.0004
  foot_mass: 0.0002
  hip_lateral_offset: 0.006       # half the pelvis width
  # Leg flexed at the start of the power stroke: ankle level with the hip, 2 cm out.
  ankle_start_forward: 0.0
  ankle_start_lateral: 0.020
  segment_drag_coefficient: 1.2   # circular cylinder in cross-flow, Re ~ 1e3-1e4
  # Inertia of a cylinder about its centre: "textbook" m (l^2/12 + r^2/4) (docs/model.md
  # §5.2 decision) or "paper", Richards (2008) Appendix B: m (l^2/16 + r^2/12).
  segment_inertia: textbook

readings:
  # Where the paper is open (docs/model.md). `frogswim calibrate` fits the alternatives side
  # by side; the velocity reading is the shipped fit's (body_velocity, chosen by
  # cross-validation: docs/calibration.md), the others docs/model.md's decisions.
  velocity_reference: body  # com: the forward model's whole-frog COM | body: a point on the body
  eq1_feet: per_foot        # per_foot: Eq. 1 is one foot's, doubled | both_feet: not doubled
  widths: half              # half: Eq. 1-2 take the half-widths | full: they take 2x (full widths)
  rotational_added_mass: paper  # paper: Eq. 2's m61 as printed | strip: 2x, by strip theory
  work: absolute            # absolute: |net force| and |joint power| (docs/model.md §5.5) | net: signed

numerics:
  # Fixed RK4 steps per power stroke (even: work is integrated by Simpson's rule). The
  # convergence study (python benchmarks/convergence.py) gives worst relative errors against
  # DOP853 at 40 steps of 3.8e-7 (peak velocity), 8.4e-7 (glide) and 2.3e-6 (distance, on a
  # stroke whose distance nearly cancels), 4x inside the 1e-5 target (1.1e-6 at 48).
  steps: 40
