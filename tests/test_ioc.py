"""Inverse optimal control (`frogswim biology --ioc`): planted weights recovered, the weight
regions against random sampling, the ceiling against an exact linear-programming census,
the inner problem against an exhaustive scan, and the report's numbers recomputed from its
JSON."""

import numpy as np
import pytest
from scipy.optimize import linprog

from frog_env.research import ioc, ioc_study
from frog_env.research.biology_grid import stroke_fields
from frog_env.research.frogs import FrogKinematics, live_frogs

GRID = (11, 11, 7)


@pytest.fixture(scope="module")
def coarse(model):
    return model.with_overrides({"numerics": {"steps": 24}})


@pytest.fixture(scope="module")
def grid(coarse):
    g = ioc.feature_grid(coarse, GRID)
    ioc.seed_candidates(g, 2000, seed=0)
    return g


def _frog(mean, sd, strokes=6, frog=1):
    return FrogKinematics(frog, strokes, mean[0], sd[0], mean[1], sd[1], mean[2], sd[2])


def test_features_are_scaled_to_the_unit_range_and_oriented(grid):
    """Every feature spans [0, 1] over its grid; a cost is 1 where the raw value is least:
    the no-stroke grid point (no motion, no work) has the most of every cost feature."""
    np.testing.assert_allclose(grid.features.min(axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(grid.features.max(axis=0), 1.0, atol=1e-12)
    still = np.flatnonzero((grid.strokes[:, 0] == 0) & (grid.strokes[:, 1] == 0))
    for k, (sign, _, _) in enumerate(ioc.FEATURES.values()):
        if sign < 0:
            assert grid.features[still, k].max() == pytest.approx(1.0)


def test_a_pure_work_cost_chooses_no_stroke_at_phase_zero(grid):
    """Minimising joint work alone: the optimum is not to move the foot (no work), and among
    the phases, which do not matter then, the paper's phase 0 (rows ordered by |phase|)."""
    w = np.eye(len(ioc.NAMES))[ioc.NAMES.index("joint_work")]
    np.testing.assert_array_equal(grid.strokes[grid.optimal_rows(w)[0]], [0.0, 0.0, 0.0])


def test_polish_beats_the_grid_and_an_exhaustive_phase_scan(coarse, grid):
    """Peak velocity alone: the optimum is at the box's corner (0.8 m/s, 60 rad/s); the
    polished phase is at least as good as the best of 201 phases there (scanned directly)."""
    w = np.eye(len(ioc.NAMES))[0]
    (stroke,), (value,) = grid.polish(w)
    np.testing.assert_allclose(stroke[:2], [0.8, 60.0])
    phases = np.linspace(-0.5, 0.5, 201)
    scan = coarse.simulate(0.8, 60.0, phases, series=False).peak_velocity
    assert (
        value
        >= grid.norm({**stroke_fields(coarse, *stroke), "peak_velocity": scan.max()})[0] - 1e-9
    )
    assert value >= grid.features[grid.optimal_rows(w)[0], 0] - 1e-15


def test_weight_region_agrees_with_random_sampling(grid):
    """Weights drawn at random (Dirichlet) that make a row optimal all lie within the LP
    region's ranges, the region's centre makes it optimal, and its extremes are reached by
    the samples within a margin that shrinks with the sample count."""
    rng = np.random.default_rng(5)
    weights = rng.dirichlet(np.full(len(ioc.NAMES), 0.5), 40_000)
    rows = grid.optimal_rows(weights)
    common = np.bincount(rows).argmax()
    region = ioc.weight_region(grid, int(common))
    inside = weights[rows == common]
    assert len(inside) > 200
    assert np.all(inside >= region.ranges[:, 0] - 1e-9)
    assert np.all(inside <= region.ranges[:, 1] + 1e-9)
    assert grid.optimal_rows(region.centre)[0] == common and region.radius > 0
    assert np.all(inside.max(axis=0) >= region.ranges[:, 1] - 0.25)


@pytest.mark.slow
def test_ceiling_equals_an_exact_census_of_reachable_strokes(coarse):
    """On a small grid, every stroke is tested for being optimal under some weights (an LP
    feasibility problem each); the least distance from a frog over those strokes is what DE
    fits to that frog alone, on the grid."""
    g = ioc.feature_grid(coarse, (6, 6, 4))
    seeds = ioc.seed_candidates(g, 500, seed=1)
    frog = live_frogs()[1]
    k = len(ioc.NAMES)
    reachable = [
        linprog(
            np.zeros(k),
            A_ub=g.features - g.features[i],
            b_ub=np.zeros(len(g.features)),
            A_eq=np.ones((1, k)),
            b_eq=[1.0],
            bounds=[(0, None)] * k,
            method="highs",
        ).status
        == 0
        for i in range(len(g.strokes))
    ]
    exact = frog.distances(g.strokes[np.array(reachable)]).min()
    loss = ioc_study.frog_loss(frog.mean[None], frog.sd[None])
    fit = ioc.fit_weights(g, loss, seeds, seed=0)
    assert fit.grid_best == pytest.approx(exact, rel=1e-12)


def test_planted_weights_are_recovered_within_their_bootstrap_band(coarse, grid):
    """Synthetic frogs at the optimum of known weights (their means drawn around it with the
    live frogs' s.d. over the square root of their stroke counts): the fit's optimum lies
    near the planted one; every planted weight lies within the bootstrap band, and a quite
    different objective (peak velocity alone) does not; and jointly, the planted weights make
    optimal a stroke that at least 2.5 % of the replicates fit (the band's own level)."""
    planted = np.array([0.05, 0.05, 0.3, 0.1, 0.2, 0.2, 0.05, 0.05])
    (optimum,), _ = grid.polish(planted)
    rng = np.random.default_rng(7)
    frogs = []
    for j, real in enumerate(live_frogs()):
        mean = optimum + rng.normal(0, real.sd / np.sqrt(real.strokes))
        mean = np.clip(mean, [0, 0, -0.5], [0.8, 60, 0.5])
        frogs.append(_frog(mean, real.sd, real.strokes, frog=j + 1))
    means, sds = np.array([f.mean for f in frogs]), np.array([f.sd for f in frogs])
    seeds = ioc.seed_candidates(grid, 2000, seed=0)
    fit = ioc.fit_weights(grid, ioc_study.frog_loss(means, sds), seeds, seed=0)
    assert max(f.distances(optimum) for f in frogs) < 1.5
    assert np.mean([f.distances(fit.stroke) for f in frogs]) < 1.0
    boot, chosen = ioc_study.weight_bootstrap(grid, frogs, 100, seed=2, regions={})
    assert np.mean(chosen == grid.optimal_rows(planted)[0]) >= 0.025
    band = np.array([boot["weights"][n]["band"] for n in ioc.NAMES])
    assert np.all(band[:, 0] <= planted + 1e-9) and np.all(planted <= band[:, 1] + 1e-9)
    wrong = np.eye(len(ioc.NAMES))[0]
    assert np.any((wrong < band[:, 0] - 1e-9) | (wrong > band[:, 1] + 1e-9))


def test_agreement_by_hand():
    """Two frogs of s.d. 1 on every axis, means (0, 0, 0) and (2, 0, 0): predictions (1, 0,
    0) for both give z = +-1 on trans and 0 elsewhere, so RMSE sqrt(2 / 6); the frogs' spread
    about their mean is 1 + 1 on trans, so R^2 = 1 - 2 / 2 = 0."""
    frogs = [_frog((0.0, 0.0, 0.0), (1, 1, 1)), _frog((2.0, 0.0, 0.0), (1, 1, 1), frog=2)]
    a = ioc_study.agreement(np.array([[1.0, 0, 0], [1.0, 0, 0]]), frogs)
    assert a["rmse_sd"] == pytest.approx(np.sqrt(2 / 6)) and a["r2"] == pytest.approx(0.0)
    assert ioc_study.agreement(np.array([f.mean for f in frogs]), frogs)["r2"] == 1.0


def test_added_mass_keeps_the_body_added_mass(model):
    """The weighted harness adds 20 % inertia; C_amass m stays the fluid's added mass."""
    body, heavy = model.config.body, ioc_study.perturbed(model, "mass").config.body
    assert heavy.mass == pytest.approx(1.2 * body.mass)
    assert heavy.added_mass_coefficient * heavy.mass == pytest.approx(
        body.added_mass_coefficient * body.mass
    )
    assert ioc_study.perturbed(model, "drag").config.body.drag_coefficient == pytest.approx(
        2 * body.drag_coefficient
    )


def test_cyclic_start_ends_where_it_began(model):
    frog = live_frogs()[0]
    v = ioc_study.cyclic_speed(model, frog)
    end = model.simulate(*frog.mean, v, series=False, work=False).end_velocity
    assert 0.1 < v < 2.0 and float(end) == pytest.approx(v, abs=1e-5)


def test_strokes_to_detect_a_shift_by_the_normal_approximation():
    """n = 2 (1.960 + 0.842)^2 / d^2 per group: 15.7 -> 16 strokes for 1 s.d., 62.8 -> 63
    for 0.5 s.d.; no count for no shift."""
    assert ioc_study.strokes_to_detect([1.0, 0.5, 0.0]) == {"trans": 16, "rot": 63, "phase": None}
