"""The `frogswim biology` report as markdown, made from its record (`biology.json`) alone:
the verdict, part 1 (inverse optimal control, `ioc_report`) where it was run, and part 2,
the single-objective scan. Tests regenerate the markdown from the file."""

from __future__ import annotations

from .ioc_report import ioc_markdown

FIGURES = {
    "ioc_distances.png": "each frog's distance: fitted on all four, held out, the best single "
    "objective held out, and the ceiling (part 1)",
    "ioc_weights.png": "the fitted weights, their bootstrap and the weights that leave the "
    "optimum unchanged (part 1)",
    "ioc_start_speed.png": "distances against the start speed (part 1)",
    "ioc_prediction.png": "the predicted change of the stroke under added drag and mass (part 1)",
    "objective_maps.png": "each objective over trans x rot (best phase at each), % of its "
    "optimum, with the frogs' mean strokes and 1-s.d. ellipses (part 2)",
    "optimum_path.png": "the optimal stroke as the cost weight or the cap grows (part 2)",
    "distance.png": "the frogs' mean distance against the cost weight and the cap, with the "
    "bootstrap band (part 2)",
    "phase.png": "lags chosen at the frogs' own amplitudes (part 2)",
}


def _pm(mean: float, sd: float, digits: int) -> str:
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def _fraction(x) -> str:
    return "-" if x is None else f"{x:.2f}"


def _join(values, spec: str) -> str:
    return ", ".join(format(v, spec) for v in values)


def _scan_rows(instances: list[dict], first: str = "parameter") -> list[str]:
    """Table of optima and distances; the first column is each row's `first` key."""
    rows = [
        f"| {first} | trans (m/s) | rot (rad/s) | phase | optimum | mean distance (95 % CI) "
        "| distance per frog | near-optimal distance per frog "
        "| value at frog means / optimum |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for x in instances:
        o, (lo, hi) = x["optimum"], x["mean_distance_ci95"]
        rows.append(
            f"| {x[first]} | {o['trans']:.3f} "
            f"| {o['rot']:.2f} | {o['phase']:+.2f}{' (bound)' if x['phase_on_bound'] else ''}"
            f"{' (vanishing stroke)' if x['vanishing_stroke'] else ''} "
            f"| {o['value']:.4g} | {x['mean_distance']:.2f} ({lo:.2f}-{hi:.2f}) "
            f"| {_join((f['distance'] for f in x['frogs']), '.2f')} "
            f"| {_join((f['near_optimal_distance'] for f in x['frogs']), '.2f')} "
            f"| {', '.join(_fraction(r['fraction_of_optimum']) for r in x['frogs'])} |"
        )
    return rows


def scan_markdown(r: dict) -> list[str]:
    """Part 2, the single-objective scan, from its record (`biology.analyse`)."""
    ref, g = r["reference"], r["grid"]
    lines = [
        "## Part 2: single objectives",
        "",
        f"The scan took {r['seconds']:.1f} s.",
        "",
        "### Verdict of the scan",
        "",
        r["verdict"]["text"],
        "",
        "### Frogs and reference stroke",
        "",
        f"Strokes: peak foot translational velocity trans (m/s), rotational velocity rot (rad/s), "
        f"phase = lag of the rotation peak behind the translation peak (fraction of the stroke). "
        f"Reference stroke (the cost's unit and the cap's): trans {ref['stroke']['trans']:g}, rot "
        f"{ref['stroke']['rot']:g}, phase 0, from rest; joint work {ref['joint_work_J']:.4g} J, "
        f"peak joint power {ref['peak_joint_power_W']:.4g} W.",
        "",
        "| frog | strokes | trans | rot | phase | peak joint power (W, / reference) "
        "| joint work (J, / reference) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for f in r["frogs"]:
        m, s = f["mean"], f["sd"]
        lines.append(
            f"| {f['frog']} | {f['strokes']} | {_pm(m['trans'], s['trans'], 2)} "
            f"| {_pm(m['rot'], s['rot'], 2)} | {_pm(m['phase'], s['phase'], 2)} "
            f"| {f['peak_joint_power_W']:.3f} ({f['peak_joint_power_fraction']:.3f}) "
            f"| {f['joint_work_J']:.4f} ({f['joint_work_fraction']:.3f}) |"
        )
    lines += [
        "",
        "### Optimal strokes and the frogs' distances",
        "",
        f"Exhaustive grid of {g['trans']} x {g['rot']} x {g['phase']} strokes (phase in "
        f"[-{g['phase_range']:g}, {g['phase_range']:g}]) from rest. Distance: Mahalanobis, over "
        "(trans, rot, phase), of the frog's mean stroke from the optimum under the frog's s.d. "
        f"(diagonal). Near-optimal distance: to the nearest grid stroke reaching "
        f"{100 * r['near_optimal']:.0f} % of the optimum. 95 % intervals: bootstrap of "
        f"{r['bootstrap']['replicates']} replicates (seed {r['bootstrap']['seed']}; "
        f"{r['bootstrap']['method']}). Frogs in the order "
        f"{_join((f['frog'] for f in r['frogs']), 'd')}.",
        "",
        "#### Objectives without a parameter",
        "",
        *_scan_rows([x for x in r["instances"] if x["parameter"] is None], "objective"),
    ]
    for name, fam in r["families"].items():
        lo, hi = fam["best_parameter_ci95"]
        counts = ", ".join(f"{p}: {c}" for p, c in fam["bootstrap_best_parameter"].items())
        unit = (
            "m/s per reference joint work"
            if fam["parameter"] == "cost_weight"
            else "fraction of the reference peak joint power"
        )
        lines += [
            "",
            f"#### {name} (scan of {fam['parameter']}, {unit})",
            "",
            f"Closest to the frogs: {fam['best_label']}, mean distance "
            f"{fam['best_mean_distance']:.2f}; the minimising parameter's 95 % bootstrap "
            f"interval {lo:g}-{hi:g} (replicates choosing each value: {counts}).",
        ]
        if fam["parameter"] == "power_cap":
            own = [f["peak_joint_power_fraction"] for f in r["frogs"]]
            lines.append(
                f"The frogs' own strokes need {min(own):.3f}-{max(own):.3f} of the "
                "reference peak joint power: a cap below that scales their own value "
                "down by (cap / power)^8."
            )
        lines += ["", *_scan_rows([x for x in r["instances"] if x["objective"] == name])]
    lines += [
        "",
        "#### Speed within each frog's own peak joint power",
        "",
        "The power cap set to the frog's own mean stroke's peak joint power: the fastest "
        "stroke within it, and the frog's peak velocity as a fraction of that stroke's.",
        "",
        "| frog | cap (W) | trans | rot | phase | peak velocity (m/s) | distance | z "
        "(trans, rot, phase) | frog's speed / optimum |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for f in r["own_power_cap"]:
        o = f["optimum"]
        lines.append(
            f"| {f['frog']} | {f['power_cap_W']:.3f} | {o['trans']:.3f} | {o['rot']:.2f} "
            f"| {o['phase']:+.2f} | {o['value']:.3f} | {f['distance']:.2f} "
            f"| {_join(f['z'].values(), '+.2f')} | {f['fraction_of_optimum']:.2f} |"
        )
    rh = r["rhythm"]
    lines += [
        "",
        "### Multi-stroke: the best constant stroke-and-glide rhythm",
        "",
        f"{rh['strokes']} strokes from rest, each followed by a glide of "
        f"0-{rh['max_glide']:g} s (the env's glide_action option; grid "
        f"{_join(rh['grid'], 'd').replace(', ', ' x ')} of "
        "trans, rot, phase, glide): the rhythm with the largest distance per time, "
        "unconstrained and with its mean joint power W / T within a budget (a fraction of "
        f"the reference stroke's work over its duration, {rh['power_unit_W']:.3f} W).",
        "",
        "| power budget | trans | rot | phase | glide (s) | D / T (m/s) | W / T (W) "
        "| distance per frog |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for x in rh["rows"]:
        budget = "none" if x["power_budget"] is None else f"{x['power_budget']:g}"
        lines.append(
            f"| {budget} | {x['trans']:.3f} | {x['rot']:.2f} | {x['phase']:+.2f} "
            f"| {x['glide']:.3f} | {x['distance_per_time']:.4f} "
            f"| {x['mean_power_W']:.4f} | {_join(x['frog_distances'], '.2f')} |"
        )
    lines += [
        "",
        "### Phase",
        "",
        "The frogs' lags against each optimum's (z = (optimum - frog) / s.d.), and the lag "
        "each objective would choose at the frog's own mean amplitudes.",
        "",
        "| objective | optimum phase | lags within 1 % of the optimum | phase z per frog "
        "| best phase at each frog's amplitudes |",
        "| --- | --- | --- | --- | --- |",
    ]
    shown = [x for x in r["instances"] if x["parameter"] is None]
    shown += [
        x
        for x in r["instances"]
        if x["label"] in {fam["best_label"] for fam in r["families"].values()}
    ]
    for x in shown:
        lo, hi = x["phase_range_within_1pct"]
        lines.append(
            f"| {x['label']} | {x['optimum']['phase']:+.2f} | {lo:+.2f} to {hi:+.2f} "
            f"| {_join((f['z']['phase'] for f in x['frogs']), '+.2f')} "
            f"| {_join((f['best_phase_at_own_amplitudes'] for f in x['frogs']), '+.3f')}"
            " |"
        )
    lines += ["", "Lists from the verdict:", ""]
    for key in (
        "positive_lag_optima",
        "phase_within_1sd_of_every_frog",
        "own_amplitude_phase_within_1sd_of_every_frog",
        "objectives_with_a_frog_within_1sd",
    ):
        items = r["verdict"][key]
        lines.append(
            f"- {key.replace('_', ' ')} ({len(items)}): {', '.join(items) if items else 'none'}"
        )
    if "ppo" in r:
        lines += [
            "",
            "### PPO on a subset",
            "",
            "PPO with configs/ppo_peak_velocity.yaml, its reward swapped; the learned "
            "(deterministic) stroke against the optimum above and the frogs.",
            "",
            "| objective | timesteps | seed | trans | rot | phase | value / optimum "
            "| distance per frog | mean distance |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for p in r["ppo"]:
            s = p["learned"]
            lines.append(
                f"| {p['objective']} | {p['timesteps']} | {p['seed']} | {s['trans']:.3f} "
                f"| {s['rot']:.2f} | {s['phase']:+.2f} | {p['fraction_of_optimum']:.3f} "
                f"| {_join(p['frog_distances'], '.2f')} | {p['mean_distance']:.2f} |"
            )
    return lines


def figure_names(r: dict) -> list[str]:
    """The figures of a record: part 1's only where it was run."""
    return [name for name in FIGURES if "ioc" in r or not name.startswith("ioc_")]


def biology_markdown(r: dict) -> str:
    """The report, made from `biology.json` alone."""
    seconds = f"the analysis, without PPO, took {r['seconds']:.1f} s"
    lines = [
        "# Which objective do live frogs' strokes optimise?",
        "",
        f"Produced by `{r['command']}` (frog_env {r['version']}; {seconds}). Every number here "
        "is in `biology.json`. Method and caveats: docs/biology.md.",
        "",
        "## Verdict",
        "",
        r["verdict"]["text"],
        "",
    ]
    if "ioc" in r:
        lines += ioc_markdown(r["ioc"]) + [""]
    lines += scan_markdown(r["scan"])
    lines += ["", "## Figures", ""]
    lines += [f"- `{name}`: {FIGURES[name]}" for name in figure_names(r)]
    return "\n".join(lines + [""])
