# Adult male Xenopus laevis, the frog of Richards (2008) J. Exp. Biol. 211:3181-3194.
# SI units. MODEL.md (the project's specification) gives the equations each value enters.
# A user file may override any subset of these keys; it is merged over this one.

fluid:
  density: 1000.0              # fresh water, MODEL.md §3

body:
  mass: 0.0255                 # 25.5 g, mean adult male (MODEL.md §1)
  # Ellipse of 2.8 cm x 1.8 cm (body width x depth of a 6.1 cm SVL frog): pi/4 * 2.8 * 1.8 cm^2.
  frontal_area: 4.0e-4
  drag_coefficient: 0.14       # C_D,body (MODEL.md §1)
  added_mass_coefficient: 0.2  # C_amass (MODEL.md §1)

foot:
  # Half-widths (mid-axis to edge, MODEL.md §1 decision) of the webbed foot: narrow at the
  # ankle, a spread web of ~2.4 cm at the toe tips.
  base_half_width: 0.003
  tip_half_width: 0.012
  # Largest tip speed c*W_r,max = 2.3 m/s at W_r,max = 60 rad/s (MODEL.md §2): c = 2.3/60.
  length: 0.0383
  drag_coefficient: 2.0        # C_D of a flat plate, top of the paper's 1.1-2.0 range

stroke:
  # Power stroke of a fast kick; with V_t,max = 0.8 m/s it gives an aft foot travel
  # A_t = 2 t V_t / pi = 6.1 cm, about the length of the extending leg.
  duration: 0.12
  max_translational_velocity: 0.8   # V_t,max, the largest measured in live frogs (MODEL.md §2)
  max_rotational_velocity: 60.0     # W_r,max, likewise
  lateral_ratio: 0.0                # lambda = v_l / v_t (MODEL.md §2 decision: 0, as the paper)

numerics:
  # Fixed RK4 steps per power stroke: the convergence study
  # (python benchmarks/convergence.py) shows 2e-6 worst relative error against DOP853 at 100 (1.2e-5 at 64).
  steps: 100
