"""The verdict of inverse optimal control in words, from its record's numbers alone
(`ioc_study.run`; docs/biology.md, part 1)."""

from __future__ import annotations

import numpy as np

PINNED_LOW = 0.1  # a weight below this in 97.5 % of the replicates is pinned near zero
REQUIRED = 0.1  # a weight above this in 97.5 % of the replicates is required
GOAL_FROGS = 3  # frogs within 1 s.d. out of sample that the goal asks for


def _list(values, spec: str = ".2f") -> str:
    return ", ".join(format(v, spec) for v in values)


def _name(feature: str) -> str:
    return feature.replace("_pct", "").replace("_", " ")


def weight_classes(boot: dict) -> dict[str, list[str]]:
    """Weights the replicates keep near zero, require, or leave free (centre bands)."""
    out = {"pinned_near_zero": [], "required": [], "free": []}
    for name, w in boot["weights"].items():
        lo, hi = w["centre_band"]
        key = "pinned_near_zero" if hi < PINNED_LOW else "required" if lo > REQUIRED else "free"
        out[key].append(name)
    return out


def verdict(r: dict) -> dict:
    """Plain-language findings: in-sample fit, leave-one-frog-out beside the best single
    objective, ceiling, weights, start speed and the prediction."""
    fit, lofo, rows = r["fit"], r["lofo"], r["start_speeds"]["rows"]
    held = [x["held_out_distance"] for x in lofo["rows"]]
    ranges = [x["held_out_range_near_fit"] for x in lofo["rows"]]
    single = [x["single"]["held_out_distance"] for x in lofo["rows"]]
    ceiling = [c["distance"] for c in r["ceiling"]]
    a, sa = lofo["agreement"], lofo["single_agreement"]
    met = lofo["within_1sd"] >= GOAL_FROGS
    lines = [
        f"Inverse optimal control, strokes from rest (the start the verdict rests on): the "
        f"composite objective fitted on all four frogs puts their mean strokes "
        f"{_list(fit['distances'])} s.d. from its optimum "
        f"({sum(d <= 1.0 for d in fit['distances'])} of 4 within 1 s.d.; Mahalanobis over "
        f"trans, rot and phase).",
        f"Out of sample (fitted on three frogs, the fourth predicted) the distances are "
        f"{_list(held)} s.d.: {lofo['within_1sd']} of 4 within 1 s.d., so the goal of "
        f"{GOAL_FROGS} of 4 is {'met' if met else 'not met'}; over the fits the three frogs "
        f"cannot tell apart (within {r['near_fit']:g} s.d. of the best) the held-out distances "
        f"span {'; '.join(f'{lo:.2f}-{hi:.2f}' for lo, hi in ranges)} "
        f"(RMSE {a['rmse_sd']:.2f} s.d., "
        f"R^2 {a['r2']:.2f} over the differences between frogs). The best single objective "
        f"chosen on the same three frogs gives {_list(single)} s.d. ({lofo['single_within_1sd']} "
        f"of 4; RMSE {sa['rmse_sd']:.2f} s.d., R^2 {sa['r2']:.2f}).",
    ]
    if max(ceiling) > 1.0:
        lines.append(
            f"Ceiling: the least distance any weights reach is {_list(ceiling)} s.d.; for "
            f"{sum(c > 1.0 for c in ceiling)} frog(s) it is above 1 s.d., where the model, not "
            f"the objective, falls short."
        )
    else:
        lines.append(
            f"Ceiling: some weights put each frog within 1 s.d. of the optimum "
            f"({_list(ceiling)} s.d.), so the model can reproduce every frog's stroke; what "
            f"remains is whether one objective does for all."
        )
    classes = weight_classes(r["bootstrap"])
    top = sorted(fit["weights"].items(), key=lambda kv: -kv[1])[:3]
    trades = r["identifiability"]["trade_offs"][:3]
    boot = r["bootstrap"]
    lines.append(
        f"Weights: the fit leans on {', '.join(f'{_name(n)} {w:.2f}' for n, w in top)}. "
        f"Over {boot['replicates']} bootstrap replicates ({boot['distinct_optima']} "
        f"distinct optimal strokes) the data require "
        f"{', '.join(map(_name, classes['required'])) or 'no weight'}, keep "
        f"{', '.join(map(_name, classes['pinned_near_zero'])) or 'no weight'} near zero "
        f"(below {PINNED_LOW:g}) and leave {', '.join(map(_name, classes['free'])) or 'none'} "
        f"free; "
        + (
            "the strongest trade-offs: "
            + "; ".join(
                f"{_name(t['pair'][0])} with {_name(t['pair'][1])} (r {t['correlation']:.2f})"
                for t in trades
            )
            if trades
            else "no pair of weights trades off (no correlation below -0.5)"
        )
        + "."
    )
    moving = rows[1:]
    lines.append(
        f"Start speed: from a running start (v0 {moving[0]['v0']:.2f}-{moving[-1]['v0']:.2f} "
        f"m/s, up to the frogs' cyclic start {min(r['start_speeds']['cyclic']):.2f}-"
        f"{max(r['start_speeds']['cyclic']):.2f} m/s, where their own stroke ends as fast as "
        f"it began) the out-of-sample mean distance is "
        f"{_list(np.mean(x['held_out_distances']) for x in moving)} s.d. against "
        f"{np.mean(held):.2f} from rest ({_list((x['held_out_within_1sd'] for x in moving), 'd')} "
        f"of 4 frogs within 1 s.d.)."
    )
    for p in r["prediction"].values():
        s, band, z = p["shift"], p["band"], p["shift_sd"]
        lines.append(
            f"Prediction, {p['change']}: the optimal stroke moves by {s['trans']:+.3f} m/s "
            f"({band['trans'][0]:+.3f} to {band['trans'][1]:+.3f}) in trans, {s['rot']:+.2f} "
            f"rad/s ({band['rot'][0]:+.2f} to {band['rot'][1]:+.2f}) in rot and "
            f"{s['phase']:+.3f} ({band['phase'][0]:+.3f} to {band['phase'][1]:+.3f}) in phase, "
            f"i.e. {z['trans']:+.2f}, {z['rot']:+.2f} and {z['phase']:+.2f} frog s.d"
            + (
                f"; about {min(counts)} strokes per condition would detect it."
                if (counts := [n for n in p["strokes_per_condition"].values() if n])
                else "."
            )
        )
    return {
        "text": " ".join(lines),
        "goal_met": bool(met or max(ceiling) > 1.0),
        "held_out_within_1sd": lofo["within_1sd"],
        "ceiling_above_1sd": [c > 1.0 for c in ceiling],
        "weights": classes,
    }
