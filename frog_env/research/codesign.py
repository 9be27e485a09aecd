"""`frogswim codesign`: the foot's shape and the stroke optimised together (docs/codesign.md).

The foot is the trapezoid of docs/model.md §1: length c, half-widths a at the ankle and b at
the tip, area c (a + b). A design is (c, a, b) within the plausible box of docs/model.md §7
and a stroke (trans, rot, phase) within FrogSwim-v0's action box, from rest. Under
`foot_area` the area is the calibrated foot's (the same webbing, shaped differently: the
length and the share of the width at the ankle vary); under `foot_mass` the foot's mass is
the calibrated foot's whatever its size (leg.foot_mass stays; its inertia about the ankle
follows the shape), so the area varies too. Every design of a grid over the shape meets
every stroke of a grid in batched calls, each stroke with its own foot
(`simulate(..., params=...)`); the best cells, and the calibrated foot where it is a design,
are then polished by Nelder-Mead over shape and stroke together, the best polish kept. The
record (`codesign`) holds every number; its report (`frog_env.research.codesign_report`) is
made from the record alone.

    record = codesign(model, "peak_velocity", constraint="foot_area")
"""

from __future__ import annotations

import time

import numpy as np

from .. import objectives, progress
from ..model import FrogModel

FOOT_KEYS = ("foot.base_half_width", "foot.tip_half_width", "foot.length")
# The plausible box of docs/model.md §7 (m): a 0.5-8 mm, b 4-25 mm, c 20-50 mm.
FOOT_BOUNDS = {
    "foot.base_half_width": (0.5e-3, 8e-3),
    "foot.tip_half_width": (4e-3, 25e-3),
    "foot.length": (20e-3, 50e-3),
}
CONSTRAINTS = {
    "foot_area": "the foot's area c (a + b) is the calibrated foot's",
    "foot_mass": "the foot's mass is the calibrated foot's; its area is free",
}
PHASE_RANGE = 0.5  # FrogSwim-v0's action box
BASE_SHARE = (0.02, 0.7)  # a / (a + b): from a pointed heel to a foot narrowing to its tip
STROKE_GRID = (9, 9, 9)  # trans, rot, phase
SHAPE_GRID = {"foot_area": (25, 25), "foot_mass": (15, 15, 5)}  # length, share | area, share
CHUNK = 150_000  # strokes per batched call
STARTS, CLIMB = 3, 16  # starts and rounds of the pattern search of each design's best stroke
POLISH_STARTS = 3  # the grid's best designs the final polish starts from
NEAR = 0.95  # designs reaching this fraction of the optimum are near-optimal


def foot_of(length, width, base_share) -> dict[str, np.ndarray]:
    """The foot's keys of a design: length c, the sum of the half-widths a + b, and the
    share of it at the ankle a / (a + b) (arrays that broadcast)."""
    width, base_share = np.asarray(width, float), np.asarray(base_share, float)
    return {
        "foot.base_half_width": base_share * width,
        "foot.tip_half_width": (1.0 - base_share) * width,
        "foot.length": np.asarray(length, float) + 0.0 * width,
    }


def in_box(foot: dict) -> np.ndarray:
    """Where a design's half-widths and length lie within `FOOT_BOUNDS`."""
    inside = True
    for key, (low, high) in FOOT_BOUNDS.items():
        inside = inside & (foot[key] >= low * (1 - 1e-12)) & (foot[key] <= high * (1 + 1e-12))
    return np.asarray(inside)


def _share(foot: dict):
    """The share of the width at the ankle, a / (a + b), of each foot."""
    return foot["foot.base_half_width"] / (
        foot["foot.base_half_width"] + foot["foot.tip_half_width"]
    )


def _share_interval(width: float) -> tuple[float, float]:
    """The shares a / (a + b) that keep a foot of half-width sum `width` (m) in the box:
    `BASE_SHARE` narrowed by each half-width's bounds. Empty (low > high) where no share
    does."""
    (a_low, a_high), (b_low, b_high) = (
        FOOT_BOUNDS["foot.base_half_width"],
        FOOT_BOUNDS["foot.tip_half_width"],
    )
    low = max(BASE_SHARE[0], a_low / width, 1.0 - b_high / width)
    high = min(BASE_SHARE[1], a_high / width, 1.0 - b_low / width)
    return low, high


def _share_of(u, width):
    """The share at `u` in [0, 1] of its interval (`_share_interval`), or None if empty. The
    polish moves `u`, so a design with a half-width on its bound is on a face of the
    polish's box, not against a curved wall in (length, share)."""
    low, high = _share_interval(width)
    return None if low > high else low + u * (high - low)


def _fraction_of(share, width) -> float:
    """`_share_of`'s inverse: where `share` lies in its interval (0 where the interval is one
    point; `share` inside it)."""
    low, high = _share_interval(width)
    return (share - low) / (high - low) if high > low else 0.0


def area(foot: dict):
    """The foot's area c (a + b), m^2 (one foot)."""
    return foot["foot.length"] * (foot["foot.base_half_width"] + foot["foot.tip_half_width"])


def _reward_function(model: FrogModel, reward: str, parameter: float | None):
    """(reward of a `StrokeResult`, whether it needs the work, the parameter in its units):
    the cost's unit and the power cap are those of the calibrated model's reference stroke,
    the same for every design."""
    if reward not in objectives.OBJECTIVES:
        raise ValueError(
            f"reward must be one of {', '.join(objectives.OBJECTIVES)} (got {reward!r})"
        )
    needs = objectives.PARAMETERS.get(reward)
    if needs is None and parameter is not None:
        raise ValueError(f"reward {reward} takes no parameter (got {parameter!r})")
    if needs is not None and parameter is None:
        what = "the cost weight lambda" if needs == "cost_weight" else "the power cap"
        raise ValueError(f"reward {reward} needs a parameter: {what}")
    reference = objectives.reference_stroke(model)
    units = {"reference_work": objectives.reference_work(model, reference)}
    value = parameter
    if needs == "power_cap":  # given as a fraction of the reference stroke's peak power
        fraction = objectives.check_parameter("power cap fraction", parameter, positive=True)
        value = fraction * float(reference.peak_joint_power)
        units["reference_peak_joint_power"] = float(reference.peak_joint_power)
    work = reward not in ("peak_velocity", "glide_velocity", "distance")

    def of(res):
        return np.asarray(
            objectives.objective_value(reward, res, value, units["reference_work"]), float
        )

    return of, work, units


def _stroke_box(model: FrogModel):
    s = model.config.stroke
    return np.array([0.0, 0.0, -PHASE_RANGE]), np.array(
        [s.max_translational_velocity, s.max_rotational_velocity, PHASE_RANGE]
    )


def _evaluate(model, of, work, feet: dict, strokes: np.ndarray, advance) -> np.ndarray:
    """The reward (S, K) of each design (`feet`: key -> (S,)) at its own strokes `strokes`
    (3, S or 1, K), in chunks of designs, each one batched call; `advance(designs done)`."""
    n_designs, k = len(feet["foot.length"]), strokes.shape[2]
    values = np.empty((n_designs, k))
    step = max(1, CHUNK // k)
    for lo in range(0, n_designs, step):
        part = slice(lo, min(lo + step, n_designs))
        mine = strokes[:, part] if strokes.shape[1] > 1 else strokes
        params = {key: column[part, None] for key, column in feet.items()}
        res = model.simulate(*mine, params=params, series=False, work=work)
        values[part] = of(res)
        advance(part.stop - part.start)
    return values


def _best_strokes(model, of, work, feet: dict, grid, advance) -> tuple[np.ndarray, np.ndarray]:
    """The best reward of every design (`feet`: key -> (S,)) over strokes, and the stroke
    reaching it (S, 3): from each design's `STARTS` best strokes of the grid, a pattern
    search of every design and start at once: the 26 neighbours of the point at its step (a
    grid spacing to begin with), moving to the best that improves, halving the step where
    none does, `CLIMB` rounds. (The objectives with a power cap have a ridge along the cap,
    where a grid's best is not the optimum and steps along the axes alone stall, and more
    than one local optimum in the phase.) `advance(n)`: n of the designs' 1 + `CLIMB` rounds
    done."""
    low, high = _stroke_box(model)
    axes = [np.linspace(lo, hi, n) for lo, hi, n in zip(low, high, grid, strict=True)]
    strokes = np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")])[:, None, :]
    values = _evaluate(model, of, work, feet, strokes, advance)
    # Each design climbs from its `STARTS` best grid strokes (its optima may be several).
    top = np.argsort(-values, axis=1)[:, :STARTS]
    n_designs, starts = top.shape
    best = np.take_along_axis(values, top, axis=1).ravel()
    where = strokes[:, 0, top.ravel()].T
    feet = {key: np.repeat(column, starts) for key, column in feet.items()}
    rows = np.arange(len(best))
    step = np.tile((high - low) / (np.array(grid) - 1), (len(rows), 1))
    offsets = np.stack([a.ravel() for a in np.meshgrid(*[np.array([-1.0, 0.0, 1.0])] * 3)])
    offsets = offsets[:, np.any(offsets != 0.0, axis=0)]  # (3, 26)
    for _ in range(CLIMB):
        trial = np.clip(
            where.T[:, :, None] + step.T[:, :, None] * offsets[:, None, :],
            low[:, None, None],
            high[:, None, None],
        )
        values = _evaluate(model, of, work, feet, trial, lambda n: None)
        j = np.argmax(values, axis=1)
        better = values[rows, j] > best
        best = np.where(better, values[rows, j], best)
        where = np.where(better[:, None], trial[:, rows, j].T, where)
        step = np.where(better[:, None], step, 0.5 * step)
        advance(n_designs)
    pick = np.argmax(best.reshape(n_designs, starts), axis=1) + starts * np.arange(n_designs)
    return best[pick], where[pick]


def _polish(model, of, work, to_design, start: np.ndarray, box: np.ndarray):
    """Nelder-Mead (scipy) from `start` over variables scaled to the unit box `box` (2, d);
    `to_design(x)` gives (foot keys, stroke) of a point, the foot None outside the plausible
    box (then the value is worse than any design's). Returns (x, value, evaluations)."""
    from scipy.optimize import minimize

    span = box[1] - box[0]

    def negative(u):
        foot, stroke = to_design(box[0] + span * u)
        if foot is None:
            return 1e3
        res = model.simulate(*stroke, params=foot, series=False, work=work)
        return -float(np.ravel(of(res))[0])

    u0 = (start - box[0]) / span
    step = np.where(u0 + 0.05 <= 1.0, 0.05, -0.05)  # into the box from an upper face
    simplex = [u0] + [u0 + step[i] * np.eye(len(u0))[i] for i in range(len(u0))]
    found = minimize(
        negative,
        u0,
        method="Nelder-Mead",
        bounds=[(0.0, 1.0)] * len(u0),
        options={"initial_simplex": simplex, "xatol": 1e-6, "fatol": 1e-10, "maxfev": 3000},
    )
    return box[0] + span * found.x, -float(found.fun), int(found.nfev)


def _design_record(foot: dict, stroke, value: float) -> dict:
    a, b, c = (float(np.ravel(foot[key])[0]) for key in FOOT_KEYS)
    return {
        "base_half_width_mm": 1e3 * a,
        "tip_half_width_mm": 1e3 * b,
        "length_mm": 1e3 * c,
        "area_cm2": 1e4 * c * (a + b),
        "base_share": a / (a + b),
        "stroke": {"trans": float(stroke[0]), "rot": float(stroke[1]), "phase": float(stroke[2])},
        "tip_speed": c * float(stroke[1]),
        "reward": value,
    }


def codesign(
    model: FrogModel,
    reward: str,
    constraint: str = "foot_area",
    parameter: float | None = None,
    shape_grid: tuple | None = None,
    stroke_grid: tuple = STROKE_GRID,
) -> dict:
    """The co-designed foot and stroke for `reward` (a `frog_env.objectives` name; its
    `parameter`: the cost weight, or the power cap as a fraction of the reference stroke's
    peak joint power) under `constraint`, beside the calibrated foot of `model` at its own
    best stroke, and the map of the best reward over the foot's shape (JSON-ready)."""
    if constraint not in CONSTRAINTS:
        raise ValueError(f"constraint must be one of {', '.join(CONSTRAINTS)} (got {constraint!r})")
    start_time = time.perf_counter()
    of, work, units = _reward_function(model, reward, parameter)
    calibrated = {
        key: np.array([getattr(model.config.foot, key.split(".")[1])]) for key in FOOT_KEYS
    }
    calibrated_area = float(area(calibrated)[0])
    shape_grid = tuple(shape_grid or SHAPE_GRID[constraint])
    lengths = np.linspace(*FOOT_BOUNDS["foot.length"], shape_grid[0])
    shares = np.linspace(*BASE_SHARE, shape_grid[-1])
    if constraint == "foot_area":
        length, share = np.meshgrid(lengths, shares, indexing="ij")
        feet = foot_of(length, calibrated_area / length, share)
        y_axis = {"name": "base_share", "label": "share of the width at the ankle, a / (a + b)"}
        y_values = shares
    else:
        low = FOOT_BOUNDS["foot.length"][0] * (
            FOOT_BOUNDS["foot.base_half_width"][0] + FOOT_BOUNDS["foot.tip_half_width"][0]
        )
        high = FOOT_BOUNDS["foot.length"][1] * (
            FOOT_BOUNDS["foot.base_half_width"][1] + FOOT_BOUNDS["foot.tip_half_width"][1]
        )
        areas = np.linspace(low, high, shape_grid[1])
        length, foot_area, share = np.meshgrid(lengths, areas, shares, indexing="ij")
        feet = foot_of(length, foot_area / length, share)
        y_axis = {"name": "area_cm2", "label": "foot area c (a + b), cm^2"}
        y_values = 1e4 * areas
    inside = in_box(feet).ravel()
    flat = {key: values.ravel()[inside] for key, values in feet.items()}
    rounds = int(inside.sum()) * (1 + CLIMB) + 1  # the designs' grid and climbs, the polish
    bar = progress.bar(total=rounds, desc="codesign", unit="design-round")
    best, where = np.full(inside.size, -np.inf), np.zeros((inside.size, 3))
    best[inside], where[inside] = _best_strokes(model, of, work, flat, stroke_grid, bar.update)
    best, where = (
        best.reshape(feet["foot.length"].shape),
        where.reshape(feet["foot.length"].shape + (3,)),
    )
    stroke_low, stroke_high = _stroke_box(model)

    # The map: the best over strokes (and, for foot_mass, over the share) at each cell.
    cell = best if constraint == "foot_area" else best.max(axis=2)
    order = [i for i in np.argsort(-best, axis=None)[:POLISH_STARTS] if np.isfinite(best.flat[i])]
    if not order:
        raise ValueError(
            f"no design of the {'x'.join(map(str, shape_grid))} shape grid lies in the "
            f"plausible box at the calibrated foot's area ({1e4 * calibrated_area:.3g} cm^2)"
        )
    tops = [np.unravel_index(int(i), best.shape) for i in order]
    grid_value = float(best[tops[0]])

    if constraint == "foot_area":
        box = np.array([[lengths[0], 0.0, *stroke_low], [lengths[-1], 1.0, *stroke_high]])

        def cell_start(t):
            return np.array(
                [length[t], _fraction_of(share[t], calibrated_area / length[t]), *where[t]]
            )

        c = float(calibrated["foot.length"][0])
        calibrated_at = [c, _fraction_of(float(_share(calibrated)[0]), calibrated_area / c)]

        def to_design(x):
            share_x = _share_of(x[1], calibrated_area / x[0])
            foot = None if share_x is None else foot_of(x[0], calibrated_area / x[0], share_x)
            return (foot if foot is not None and in_box(foot) else None), x[2:]
    else:
        box = np.array(
            [[lengths[0], areas[0], 0.0, *stroke_low], [lengths[-1], areas[-1], 1.0, *stroke_high]]
        )

        def cell_start(t):
            fraction = _fraction_of(share[t], foot_area[t] / length[t])
            return np.array([length[t], foot_area[t], fraction, *where[t]])

        c = float(calibrated["foot.length"][0])
        calibrated_at = [
            c,
            calibrated_area,
            _fraction_of(float(_share(calibrated)[0]), calibrated_area / c),
        ]

        def to_design(x):
            share_x = _share_of(x[2], x[1] / x[0])
            foot = None if share_x is None else foot_of(x[0], x[1] / x[0], share_x)
            return (foot if foot is not None and in_box(foot) else None), x[3:]

    # The calibrated foot at its own best stroke: the same search over the stroke alone.
    own, own_stroke = _best_strokes(model, of, work, calibrated, stroke_grid, lambda n: None)
    stroke_box = np.array([stroke_low, stroke_high])
    s, own_value, own_evaluations = _polish(
        model, of, work, lambda s: (calibrated, s), own_stroke[0], stroke_box
    )
    # The polish starts from the grid's best designs and, where the calibrated foot is one
    # of the designs, from it at its best stroke, so the optimum is never below it; the
    # best polish is the optimum (each is local, on a ridge along a cap).
    starts = [cell_start(t) for t in tops]
    own_share = float(_share(calibrated)[0])
    if in_box(calibrated)[0] and BASE_SHARE[0] <= own_share <= BASE_SHARE[1]:
        starts.append(np.array([*calibrated_at, *s]))
    polished = [_polish(model, of, work, to_design, start, box) for start in starts]
    x, value, _ = max(polished, key=lambda found: found[1])
    evaluations = sum(found[2] for found in polished)
    optimum_foot, optimum_stroke = to_design(x)
    bar.update()
    bar.close()
    optimum = _design_record(optimum_foot, optimum_stroke, value)
    own_design = _design_record(calibrated, s, own_value)
    near = cell >= NEAR * value if value > 0 else cell >= value - abs(value) * (1 - NEAR)
    return {
        "reward": reward,
        "parameter": parameter,
        "units": units,
        "constraint": constraint,
        "constraint_text": CONSTRAINTS[constraint],
        "foot_bounds_mm": {key: [1e3 * lo, 1e3 * hi] for key, (lo, hi) in FOOT_BOUNDS.items()},
        "base_share_range": list(BASE_SHARE),
        "stroke_box": {"low": stroke_low.tolist(), "high": stroke_high.tolist()},
        "stroke_grid": list(stroke_grid),
        "shape_grid": list(shape_grid),
        "calibrated": own_design,
        "optimum": optimum,
        "grid_optimum_reward": grid_value,
        "calibrated_over_optimum": own_value / value if value else None,
        "length_ratio": own_design["length_mm"] / optimum["length_mm"],
        "area_ratio": own_design["area_cm2"] / optimum["area_cm2"],
        "evaluations": {
            "grid": (int(inside.sum()) + 1) * int(np.prod(stroke_grid)),
            "climb": (int(inside.sum()) + 1) * STARTS * 26 * CLIMB,
            "polish": evaluations + own_evaluations,
        },
        "map": {
            "x": {
                "name": "length_mm",
                "label": "foot length c, mm",
                "values": (1e3 * lengths).tolist(),
            },
            "y": {**y_axis, "values": y_values.tolist()},
            "reward": [[float(v) if np.isfinite(v) else None for v in row] for row in cell],
            "near_optimal": [[bool(v) for v in row] for row in near & np.isfinite(cell)],
        },
        "seconds": time.perf_counter() - start_time,
    }
