"""Live-frog statistics (Mahalanobis distance, bootstrap) against hand-worked examples, and
the `frogswim biology` report: numbers reproducible from its JSON, every scanned value shown."""

import json

import numpy as np
import pytest
from scipy import stats
from scipy.spatial.distance import mahalanobis

from frog_env import cli
from frog_env.config import shipped_configs
from frog_env.research import biology as br
from frog_env.research import biology_report
from frog_env.research.frogs import FrogKinematics, bootstrap_mean_distances, live_frogs


def _frog(mean, sd, strokes=6, frog=1):
    return FrogKinematics(frog, strokes, mean[0], sd[0], mean[1], sd[1], mean[2], sd[2])


def test_mahalanobis_by_hand():
    # z = (0.3 / 0.1, 40 / 10, 0) = (3, 4, 0): distance 5; and (0, 0, -3): distance 3.
    frog = _frog((0.4, 25.0, 0.2), (0.1, 10.0, 0.1))
    np.testing.assert_allclose(frog.distances([[0.7, 65.0, 0.2], [0.4, 25.0, -0.1]]), [5.0, 3.0])
    np.testing.assert_allclose(frog.z_scores([0.7, 65.0, 0.2]), [3.0, 4.0, 0.0])
    # The same as scipy's own function with the inverse diagonal covariance.
    x = np.array([0.55, 31.0, 0.05])
    assert frog.distances(x) == pytest.approx(
        mahalanobis(x, frog.mean, np.diag(1 / frog.sd**2)), rel=1e-12
    )


def test_live_frog_table():
    frogs = live_frogs()
    assert [f.strokes for f in frogs] == [6, 6, 6, 5]  # 23 strokes (docs/model.md §8)
    assert frogs[1].phase_mean == pytest.approx(0.25) and frogs[0].rot_sd == pytest.approx(9.28)


def test_bootstrap_of_one_frog_is_a_chi_distribution():
    """One frog, the stroke at its mean: the mean of its n drawn strokes is N(mean, sd^2 / n)
    per axis, so the distance is chi with 3 degrees of freedom over sqrt(n)."""
    frog = _frog((0.4, 25.0, 0.1), (0.05, 3.0, 0.05), strokes=6)
    d = bootstrap_mean_distances(
        [frog], frog.mean[None], 4000, seed=1, max_trans=0.8, max_rot=60.0
    )[:, 0]
    expected = stats.chi(3, scale=1 / np.sqrt(6))
    assert d.mean() == pytest.approx(expected.mean(), abs=4 * expected.std() / np.sqrt(4000))
    assert stats.kstest(d, expected.cdf).pvalue > 1e-3


def test_bootstrap_resamples_frogs_with_replacement():
    """Two frogs, the stroke at frog A's mean, frog B 100 s.d. away: a replicate draws A twice
    (mean distance ~0.65), once (~50) or never (~100), with probabilities 1/4, 1/2, 1/4."""
    a = _frog((0.4, 25.0, 0.1), (0.05, 3.0, 0.05))
    b = _frog((0.5, 25.0, 0.1), (0.001, 3.0, 0.05), frog=2)
    n = 4000
    d = bootstrap_mean_distances([a, b], a.mean[None], n, seed=2, max_trans=0.8, max_rot=60.0)[:, 0]
    counts = [np.sum(d < 10), np.sum((d > 40) & (d < 60)), np.sum(d > 90)]
    assert sum(counts) == n
    for count, p in zip(counts, (0.25, 0.5, 0.25), strict=True):
        assert abs(count - p * n) < 4 * np.sqrt(n * p * (1 - p))


def test_bootstrap_refuses_no_replicates():
    with pytest.raises(ValueError, match="replicates"):
        bootstrap_mean_distances(live_frogs(), [[0.4, 25, 0.2]], 0, 0, 0.8, 60.0)


def test_best_index_prefers_phase_zero_among_ties():
    values = np.array([1.0, 3.0, 3.0, 3.0, 2.0])
    phase = np.array([0.0, -0.4, 0.1, 0.3, 0.0])
    assert br.best_index(values, phase) == 2


@pytest.fixture(scope="module")
def report(model, tmp_path_factory):
    out = tmp_path_factory.mktemp("biology")
    coarse = model.with_overrides({"numerics": {"steps": 24}})  # the report, not its numerics
    result = br.write_report(
        coarse,
        out,
        grid=(9, 9, 5),
        replicates=40,
        seed=3,
        rhythm_grid=(5, 5, 3, 3),
        command="frogswim biology --ioc --out X --grid 9 9 5",
        ioc=True,
        ioc_replicates=10,
        ioc_options={"start_speeds": 2},
    )
    return out, result["scan"], coarse


def test_report_markdown_is_reproducible_from_its_json(report):
    out, _, _ = report
    saved = json.loads((out / "biology.json").read_text())
    assert biology_report.biology_markdown(saved) == (out / "biology.md").read_text()
    names = biology_report.figure_names(saved)
    part_2 = ["objective_maps.png", "optimum_path.png", "distance.png", "phase.png"]
    assert [n for n in names if not n.startswith("ioc_")] == part_2
    assert len(names) == 8  # and part 1's four
    for name in biology_report.figure_names(saved):
        assert (out / name).stat().st_size > 10_000


def test_ioc_report_is_recomputable_from_its_json(report):
    """Part 1 (inverse optimal control): its numbers follow from the numbers next to them:
    each held-out distance from the predicted stroke and the frog's table row, RMSE from the
    z-scores, each prediction's optimum from the fit's plus the shift, and the verdict opens
    the report."""
    out, _, _ = report
    saved = json.loads((out / "biology.json").read_text())
    md = (out / "biology.md").read_text()
    assert md.index("## Verdict") < md.index("## Part 1") < md.index("## Part 2")
    r, frogs = saved["ioc"], saved["scan"]["frogs"]
    z_all = []
    for k, row in enumerate(r["lofo"]["rows"]):
        m, s = frogs[k]["mean"], frogs[k]["sd"]
        z = [(row["optimum"][a] - m[a]) / s[a] for a in ("trans", "rot", "phase")]
        assert row["held_out_distance"] == pytest.approx(np.linalg.norm(z), rel=1e-9)
        lo, hi = row["held_out_range_near_fit"]
        assert lo <= hi
        z_all += z
    assert r["lofo"]["agreement"]["rmse_sd"] == pytest.approx(np.sqrt(np.mean(np.square(z_all))))
    for c in r["ceiling"]:
        assert c["distance"] == pytest.approx(c["distances"][c["frog"] - 1], rel=1e-12)
    for p in r["prediction"].values():
        for a in ("trans", "rot", "phase"):
            assert p["optimum"][a] == pytest.approx(r["fit"]["optimum"][a] + p["shift"][a])
    weights = np.array(list(r["fit"]["weights"].values()))
    assert weights.min() >= 0 and weights.sum() == pytest.approx(1.0)
    assert saved["verdict"]["text"] == r["verdict"]["text"]
    assert [row["v0"] for row in r["start_speeds"]["rows"]][0] == 0.0


def test_every_scanned_parameter_is_reported(report):
    _, r, _ = report
    for name, scan in (
        ("cost_peak_velocity", br.COST_WEIGHTS),
        ("cost_glide_velocity", br.COST_WEIGHTS),
        ("power_limited_peak_velocity", br.POWER_CAP_FRACTIONS),
    ):
        assert [x["parameter"] for x in r["instances"] if x["objective"] == name] == list(scan)
    assert r["scans"]["cost_weights"] == list(br.COST_WEIGHTS)


def test_cost_weight_limits_and_monotone_work(report):
    """lambda = 0 is plain speed; and maximising speed - lambda * work over the grid, the
    optimum's work cannot grow with lambda (compare the optima at lambda1 < lambda2)."""
    _, r, _ = report
    by = {x["label"]: x for x in r["instances"]}
    assert by["cost_peak_velocity (lambda 0)"]["optimum"] == by["peak_velocity"]["optimum"]
    assert by["cost_glide_velocity (lambda 0)"]["optimum"] == by["glide_velocity"]["optimum"]
    optima = [x["grid_optimum"] for x in r["instances"] if x["objective"] == "cost_peak_velocity"]
    work = (
        report[2]
        .simulate(
            [o["trans"] for o in optima],
            [o["rot"] for o in optima],
            [o["phase"] for o in optima],
            series=False,
        )
        .joint_work
    )
    assert np.all(np.diff(work) <= 1e-12)


def test_frog_distances_match_their_z_scores(report):
    _, r, _ = report
    for x in r["instances"]:
        for f in x["frogs"]:
            z = np.array(list(f["z"].values()))
            assert f["distance"] == pytest.approx(np.linalg.norm(z), rel=1e-9)
            assert f["near_optimal_distance"] <= f["distance"] + 1e-12
        assert x["mean_distance"] == pytest.approx(np.mean([f["distance"] for f in x["frogs"]]))


@pytest.mark.parametrize(
    "argv, message",
    [
        (["biology", "--out", "x", "--grid", "9", "9", "1"], "--grid: must be >= 2 (got 1)"),
        (
            ["biology", "--out", "x", "--replicates", "zero"],
            "--replicates: must be an integer (got 'zero')",
        ),
        (["biology", "--out", "x", "--ioc-replicates", "0"], "--ioc-replicates: must be >= 1"),
    ],
)
def test_biology_cli_bad_arguments(argv, message, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("frogswim: error:") and message in err and err.count("\n") == 1


def test_economy_grows_as_the_stroke_vanishes(model, report):
    """Distance ~ amplitude, joint work ~ amplitude^2 for small strokes: economy ~ 1 / amplitude,
    so its optimum is the vanishing stroke, and the report says so."""
    from frog_env.objectives import economy

    res = model.simulate(
        0.8 * np.array([0.01, 0.03]), 60 * np.array([0.01, 0.03]), 0.25, series=False
    )
    ratio = economy(res.distance, res.joint_work)
    assert ratio[0] / ratio[1] == pytest.approx(3.0, rel=0.1)
    _, r, _ = report
    by = {x["label"]: x for x in r["instances"]}
    assert by["economy"]["vanishing_stroke"] and "economy" in r["verdict"]["text"]
    assert not by["peak_velocity"]["vanishing_stroke"]


def test_rhythm_budgets_bind(report):
    """Under a mean-power budget the best constant rhythm's W / T stays within it, and its
    distance per time cannot fall as the budget grows (each budget's set holds the last's)."""
    _, r, _ = report
    rows = [x for x in r["rhythm"]["rows"] if x["power_budget"] is not None]
    unit = r["rhythm"]["power_unit_W"]
    assert all(x["mean_power_W"] <= x["power_budget"] * unit * (1 + 1e-12) for x in rows)
    assert np.all(np.diff([x["distance_per_time"] for x in rows]) >= 0)
    free = r["rhythm"]["rows"][0]
    assert free["power_budget"] is None
    assert free["distance_per_time"] >= max(x["distance_per_time"] for x in rows)


def test_rhythm_config_makes_a_stroke_and_glide_env():
    """configs/ppo_rhythm.yaml: 4 action components (the glide) and an undiscounted return,
    which is the episode's D / T only with gamma = 1."""
    import gymnasium as gym

    from frog_env.agents.train import load_run_config

    config = load_run_config(shipped_configs()["ppo_rhythm"])
    assert config["gamma"] == 1.0
    env = gym.make("FrogSwim-v0", **config["env_kwargs"])
    assert env.action_space.shape == (4,)


def test_check_finite_names_the_bad_number():
    br.check_finite({"a": [1.0, {"b": 2.0}], "c": None, "d": "text"})
    with pytest.raises(ValueError, match=r"result\.a\[1\]\.b is not finite"):
        br.check_finite({"a": [1.0, {"b": float("nan")}]})
