"""Part 1 of the `frogswim biology --ioc` report, inverse optimal control, as markdown made
from its record (`ioc_study.run`) alone."""

from __future__ import annotations

import numpy as np

AXES = ("trans", "rot", "phase")


def _join(values, spec: str = ".2f") -> str:
    return ", ".join(format(v, spec) for v in values)


def _stroke(x: dict) -> str:
    return f"{x['trans']:.3f}, {x['rot']:.2f}, {x['phase']:+.3f}"


def _top(weights: dict, n: int = 3) -> str:
    return ", ".join(f"{k} {v:.2f}" for k, v in sorted(weights.items(), key=lambda kv: -kv[1])[:n])


def _band(band, spec: str = ".3f") -> str:
    return f"{band[0]:{spec}} to {band[1]:{spec}}"


def _agreement(a: dict) -> str:
    axes = a["rmse_sd_per_axis"]
    return (
        f"RMSE {a['rmse_sd']:.2f} s.d. (trans {axes['trans']:.2f}, rot {axes['rot']:.2f}, "
        f"phase {axes['phase']:.2f}), R^2 {a['r2']:.2f}"
    )


def features_table(r: dict) -> list[str]:
    lines = [
        "| feature | meaning | unit | enters as | low | span |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, f in r["features"].items():
        n = r["normalisation"][name]
        lines.append(
            f"| {name} | {f['meaning']} | {f['unit']} | "
            f"{'benefit (+)' if f['orientation'] > 0 else 'cost (-)'} | {n['low']:.4g} "
            f"| {n['span']:.4g} |"
        )
    return lines


def weights_table(r: dict) -> list[str]:
    fit, region, boot = r["fit"], r["fit"]["region"], r["bootstrap"]["weights"]
    lines = [
        "| weight | fitted | region (weights with the same grid optimum) "
        "| bootstrap: centre median (95 %) | bootstrap: weights consistent (95 %) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name, w in fit["weights"].items():
        b = boot[name]
        lines.append(
            f"| {name} | {w:.3f} | {_band(region['ranges'][name])} | {b['centre_median']:.3f} "
            f"({_band(b['centre_band'])}) | {_band(b['band'])} |"
        )
    return lines


def ioc_markdown(r: dict) -> list[str]:
    """Part 1's sections."""
    fit, lofo, boot = r["fit"], r["lofo"], r["bootstrap"]
    de = r["de"]
    lines = [
        "## Part 1: inverse optimal control",
        "",
        f"The study took {r['seconds']:.1f} s. Objective: the weighted sum of the features "
        "below, each oriented (costs negated) and scaled to [0, 1] over the grid of strokes "
        f"from rest (low and span of the oriented value), weights on the simplex. Inner problem: "
        f"the best of the {' x '.join(map(str, r['grid']))} grid strokes (start speed "
        f"{r['start_speed']:g} m/s). Outer problem: scipy's "
        f"differential evolution (population {de['popsize']} per weight, at most "
        f"{de['maxiter']} generations, seed {de['seed']}) over the weights, on the "
        f"{r['candidates']} grid strokes that some weights make optimal (found by "
        f"{r['probes']} probes and every fit). Then the inner problem is solved on the model "
        f"(compass search from the best grid stroke) for the {de['finalists']} best members of "
        "DE's last population and the centre of the region of weights that make its best grid "
        "stroke optimal (linear programming); the fit is the one whose polished optimum has "
        "the least loss. Distances: Mahalanobis over (trans, rot, phase) under each frog's s.d.",
        "",
        *features_table(r),
        "",
        "### Fit on all four frogs",
        "",
        f"Optimal stroke (trans m/s, rot rad/s, phase): {_stroke(fit['optimum'])}; distance per "
        f"frog {_join(fit['distances'])} (mean {fit['loss']:.2f}; on the grid, the fitted "
        f"weights' best stroke {fit['grid_optimum_loss']:.2f} and the best any weights reach "
        f"{fit['grid_best_loss']:.2f}); {_agreement(r['agreement_in_sample'])}.",
        "",
        *weights_table(r),
        "",
        "### Leave one frog out",
        "",
        "Fitted on the other three frogs, the optimum predicts the held-out frog's mean "
        "stroke. Beside it, the single objective (of part 2's scan) that the same three frogs "
        "would choose. z = (optimum - frog) / s.d. Indistinguishable fits: the grid strokes "
        "that some weights make optimal and whose mean distance from the three training frogs "
        f"is within {r['near_fit']:g} s.d. of the best; the range of the held-out frog's "
        "distance over them (grid strokes, unpolished) shows how much the prediction rests "
        "on which of them the fit picks.",
        "",
        "| held-out frog | weights fitted on the other three | predicted stroke | distance "
        "| z (trans, rot, phase) | distance over indistinguishable fits "
        "| single objective chosen on the three | its distance |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for k, row in enumerate(lofo["rows"]):
        single = row["single"]
        lines.append(
            f"| {row['frog']} | {_top(row['weights'])} | {_stroke(row['optimum'])} "
            f"| {row['held_out_distance']:.2f} | {_join(row['z'][k].values(), '+.2f')} "
            f"| {_band(row['held_out_range_near_fit'], '.2f')} | {single['label']} "
            f"| {single['held_out_distance']:.2f} |"
        )
    lines += [
        "",
        f"Within 1 s.d. out of sample: {lofo['within_1sd']} of 4 frogs (single objective: "
        f"{lofo['single_within_1sd']} of 4). Inverse optimal control: "
        f"{_agreement(lofo['agreement'])}; single objective: "
        f"{_agreement(lofo['single_agreement'])}. RMSE is over the 12 held-out values in each "
        "frog's s.d. (Veerkamp et al. 2021 report 3.5-4.6 s.d. for single criteria and 2.10 for "
        "a weighted one over gait variables); R^2 = 1 - sum z^2 / the frogs' own spread about "
        "their mean, in the same units: the share of the differences between frogs predicted.",
        "",
        "### Ceiling",
        "",
        "The least distance any weights reach, fitted to each frog alone.",
        "",
        "| frog | ceiling | optimal stroke | weights |",
        "| --- | --- | --- | --- |",
    ]
    for c in r["ceiling"]:
        stroke, weights = _stroke(c["optimum"]), _top(c["weights"])
        lines.append(f"| {c['frog']} | {c['distance']:.2f} | {stroke} | {weights} |")
    ident = r["identifiability"]
    lines += [
        "",
        "### Weights: bootstrap and identifiability",
        "",
        f"{boot['replicates']} replicates (seed {boot['seed']}; frogs resampled, then each "
        "frog's strokes drawn from its mean +- s.d.), each refitted over the candidate strokes "
        f"(the exact outer optimum among them): {boot['distinct_optima']} distinct optimal "
        f"strokes, the commonest in {100 * boot['largest_share']:.0f} % of the replicates. A "
        "replicate's weights are the region of weights that make its stroke the grid optimum "
        "(linear programming); its centre is the centre of the largest ball within it. "
        "'Weights consistent' is the 2.5th percentile of the regions' least value to the "
        "97.5th of their largest.",
        "",
        f"Pinned near zero: {', '.join(r['verdict']['weights']['pinned_near_zero']) or 'none'}; "
        f"required: {', '.join(r['verdict']['weights']['required']) or 'none'}; free: "
        f"{', '.join(r['verdict']['weights']['free']) or 'none'}. Trade-offs (correlation of "
        "the replicates' centres below -0.5): "
        + (
            "; ".join(
                f"{t['pair'][0]} / {t['pair'][1]} {t['correlation']:.2f}"
                for t in ident["trade_offs"]
            )
            or "none"
        )
        + ".",
    ]
    lines += start_speed_section(r) + prediction_section(r)
    return lines


def start_speed_section(r: dict) -> list[str]:
    st = r["start_speeds"]
    lines = [
        "",
        "### Start speed",
        "",
        f"The frogs' cyclic start (their own mean stroke ends as fast as it began: the fastest "
        f"start of a burst without glides): {_join(st['cyclic'])} m/s. At each start speed the "
        "features are normalised over that speed's grid and everything is refitted; the single "
        "objective is the best single feature chosen on three frogs.",
        "",
        "| v0 (m/s) | fitted weights | in-sample distances | held-out distances (within 1 s.d.) "
        "| best single feature, held out | ceilings | RMSE held out (s.d.) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for row in st["rows"]:
        lines.append(
            f"| {row['v0']:.2f} | {_top(row['fit']['weights'])} | {_join(row['fit']['distances'])} "
            f"| {_join(row['held_out_distances'])} ({row['held_out_within_1sd']}) "
            f"| {_join(row['single_held_out_distances'])} | {_join(row['ceilings'])} "
            f"| {row['agreement']['rmse_sd']:.2f} |"
        )
    best = min(st["rows"], key=lambda x: np.mean(x["held_out_distances"]))
    lines += [
        "",
        f"The verdict rests on the start from rest ({r['start_speed']:g} m/s); the least mean "
        f"held-out distance is at v0 = {best['v0']:.2f} m/s.",
    ]
    return lines


def prediction_section(r: dict) -> list[str]:
    lines = [
        "",
        "### Prediction: a heavier or draggier frog",
        "",
        "The fitted objective held fixed (the same weights; features normalised as for the "
        "unchanged body), the optimal stroke of the changed body, minus the unchanged one's. "
        "Band: 95 % over the bootstrap replicates' weights. Strokes to detect it: per "
        "condition, two groups, two-sided 5 %, 80 % power, at the frogs' mean s.d.",
        "",
        "| change | trans (m/s) | rot (rad/s) | phase | in frog s.d. (trans, rot, phase) "
        "| strokes to detect it (trans, rot, phase) | optimum under the change |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for p in r["prediction"].values():
        s, b = p["shift"], p["band"]
        counts = ", ".join(
            "-" if n is None else str(n) for n in p["strokes_per_condition"].values()
        )
        lines.append(
            f"| {p['change']} | {s['trans']:+.4f} ({_band(b['trans'], '+.4f')}) "
            f"| {s['rot']:+.3f} ({_band(b['rot'], '+.3f')}) "
            f"| {s['phase']:+.4f} ({_band(b['phase'], '+.4f')}) "
            f"| {_join(p['shift_sd'].values(), '+.2f')} "
            f"| {counts} "
            f"| {_stroke(p['optimum'])} |"
        )
    return lines
