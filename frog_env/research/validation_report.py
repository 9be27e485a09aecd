"""Text and Markdown of the validation record (frog_env.research.validation), made from the
record alone: every row of frog_env/data/published.yaml beside the model, with its
tolerance and verdict, the row counts, the meanings of V12's "net drag" and each fit's
verdicts (docs/reproduction.md)."""

from __future__ import annotations

import textwrap

NO_FITS = "No record of `frogswim calibrate --cross-validate` is shipped."


def _value(v) -> str:
    if v is None:
        return "undefined"
    if isinstance(v, list):
        return f"{min(v):.3g} to {max(v):.3g}"
    return f"{v:.4g}"


def _unit(n: dict) -> str:
    return "" if n["unit"] == "1" else f" {n['unit']}"


def _error(n: dict) -> str:
    if n["undefined"]:
        return "leg out of reach"
    if n["error"] is None:
        return f"z {n['z']:+.2f}"
    unit = " pt" if n["tolerance"] == "5 points" else " %"
    return f"{n['error']:+.1f}{unit}"


def counts_sentence(counts: dict) -> str:
    return (
        f"{counts['reproduced']} of {counts['comparable']} comparable rows reproduced "
        f"({counts['numbers_reproduced']} of {counts['numbers']} numbers; "
        f"{counts['rows'] - counts['comparable']} row not reproducible)"
    )


def _fitted_note(record: dict) -> str:
    """That the shipped fit saw every row (docs/calibration.md); nothing for a --config."""
    if record["config_file"] is not None:
        return ""
    repeating = [r["id"] for r in record["rows"] if any(n["repeats"] for n in r["numbers"])]
    but = f" but {' and '.join(repeating)}'s that repeat others" if repeating else ""
    return (
        f" The shipped fit was fitted to every row (every number{but}), so its verdicts are"
        " fits, not predictions: each row's out-of-sample error is in docs/calibration.md"
        " (`frogswim calibrate --cross-validate`)."
    )


def validation_text(record: dict) -> str:
    """The table, then each recorded fit's rows and V12's meanings, in plain text."""
    lines = [
        f"Every result the paper prints beside the model ({record['command']}); tolerance "
        f"{record['tolerance']}; z: distance from the paper's claim in tolerance units",
        f"{'row':<5}{'quantity':<54}{'paper':>14}{'model':>16}{'error':>10}  {'number':<10} row",
    ]
    for row in record["rows"]:
        if not row["numbers"]:
            lines.append(
                f"{row['id']:<5}{_short(row['quantity'], 53):<54}{'':>40}  {row['verdict']}"
            )
        for i, n in enumerate(row["numbers"]):
            label = _short(row["quantity"], 53) if i == 0 else "  " + n["observable"][:50]
            label += "*" if n["repeats"] else ""
            verdict = row["verdict"] if i == 0 else ""
            lines.append(
                f"{row['id'] if i == 0 else '':<5}{label:<54}{n['paper_text']:>14}"
                f"{_value(n['model']):>16}{_error(n):>10}  {n['verdict']:<10} {verdict}"
            )
    lines.append(counts_sentence(record["counts"]) + f"; {record['seconds']:.1f} s.")
    if any(n["repeats"] for r in record["rows"] for n in r["numbers"]):
        lines.append(
            "* follows from printed numbers (published.yaml's repeats): judged, not fitted."
        )
    if _fitted_note(record):
        lines.append(_fitted_note(record).strip())
    return "\n".join(
        lines
        + _fits_text(record)
        + _drag_text(record["drag_meanings"])
        + _peak_text(record["peak_meanings"])
    )


def _strokes(meanings: dict) -> list[str]:
    """The strokes V12's meanings are measured on."""
    return list(next(iter(meanings["meanings"].values()))["cv_pct"])


def _short(text: str, width: int) -> str:
    return textwrap.shorten(text, width, placeholder=" ...")


def _fits_text(record: dict) -> list[str]:
    """Each recorded fit's count of rows reproduced, and the rows it leaves off."""
    if not record["fits"]:
        return ["", NO_FITS]
    lines = [
        "",
        "Under each fit and reading of `frogswim calibrate` (frog_env/data/calibration_fits.json):",
        f"{'targets':<8}{'objective':<15}{'reading':<23}{'rows':<7}  off",
    ]
    for f in record["fits"]:
        off = [i for i, v in f["verdicts"].items() if v == "off"]
        lines.append(
            f"{f['targets']:<8}{f['objective'].replace('_', ' '):<15}{f['reading']:<23}"
            f"{f['counts']['reproduced']:>2} / {f['counts']['comparable']}  {' '.join(off)}"
        )
    return lines


def _stroke_table_text(strokes, rows, digits: int) -> list[str]:
    """A plain-text table of candidate meanings: a column a stroke, a line a meaning (`rows`:
    (its value by stroke, its text))."""
    lines = ["".join(f"{s.replace('_', ' '):>17}" for s in strokes) + "  meaning"]
    for values, text in rows:
        lines.append("".join(f"{values[s]:>17.{digits}f}" for s in strokes) + f"  {text}")
    return lines


def _stroke_table_markdown(strokes, rows, digits: int) -> list[str]:
    """The same table in markdown."""
    lines = [
        "| meaning | " + " | ".join(s.replace("_", " ") for s in strokes) + " |",
        "| --- |" + " --- |" * len(strokes),
    ]
    for values, text in rows:
        lines.append(f"| {text} | " + " | ".join(f"{values[s]:.{digits}f}" for s in strokes) + " |")
    return lines


def _drag_text(meanings: dict) -> list[str]:
    """V12's candidate meanings of "net drag": their coefficient of variation per stroke."""
    d, strokes = meanings["draws"], _strokes(meanings)
    lines = [
        "",
        f'V12\'s "net drag", each candidate meaning: its coefficient of variation (%) over '
        f"{d['n']} draws of the foot's C_D ~ U({d['low']:g}, {d['high']:g}); the paper: <2 %",
    ]
    rows = [(e["cv_pct"], e["description"]) for e in meanings["meanings"].values()]
    return lines + _stroke_table_text(strokes, rows, 2)


def _peak_text(meanings: dict) -> list[str]:
    """V4's candidate meanings of "peak": the ratio per stroke, beside the paper's."""
    paper = meanings["paper"]
    lines = [
        "",
        'V4\'s "peak added mass to peak drag thrust ratio", each meaning of "peak"; the paper: '
        + ", ".join(f"{v:g} ({s.replace('_', ' ')})" for s, v in paper.items()),
    ]
    rows = _peak_rows(meanings)
    return lines + _stroke_table_text(paper, rows, 3) + [_peak_out_of_sample(meanings)]


def _peak_rows(meanings: dict) -> list[tuple[dict, str]]:
    """V4's meanings as table rows: (the ratio by stroke, the meaning in words)."""
    return [
        (e["ratio"], e["label"] + (" (judged)" if e["judged"] else "") + f": {e['description']}")
        for e in meanings["meanings"].values()
    ]


def _peak_out_of_sample(meanings: dict) -> str:
    """How many recorded candidates' fits without V4 predict it, under each meaning."""
    oos = meanings["out_of_sample"]
    if oos is None:
        return "No record of `frogswim calibrate --cross-validate`: no out-of-sample test of V4."
    parts = []
    for m, entry in oos["meanings"].items():
        strokes = "; ".join(
            f"{s.replace('_', ' ')} {entry['within_by_stroke'][s]}, predicting {lo:.3f}-{hi:.3f}"
            for s, (lo, hi) in entry["range"].items()
        )
        label = meanings["meanings"][m]["label"]
        parts.append(
            f"under the {label}, {entry['reproduced']} reproduce the row (within tolerance: "
            f"{strokes})"
        )
    return (
        f"Out of sample, by each of the {oos['candidates']} recorded candidates' fit without V4 "
        "(calibration_fits.json): " + "; ".join(parts) + "."
    )


def peak_markdown(meanings: dict) -> list[str]:
    paper = meanings["paper"]
    lines = [
        'Row V4, the paper\'s "peak added mass to peak drag thrust ratio", under each meaning '
        'of "peak" (docs/model.md §7).',
        "",
    ]
    rows = _peak_rows(meanings)
    table = _stroke_table_markdown(paper, rows, 3)
    paper_row = "| the paper | " + " | ".join(f"{v:g}" for v in paper.values()) + " |"
    return lines + table[:2] + [paper_row] + table[2:] + ["", _peak_out_of_sample(meanings)]


def table_markdown(record: dict) -> list[str]:
    """The validation table: one line a number, its row's verdict on its first."""
    lines = [
        "| row | quantity | paper | model | error | tolerance | number | row verdict |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for row in record["rows"]:
        if not row["numbers"]:
            lines.append(
                f"| {row['id']} | {row['quantity']} | | | | | | **{row['verdict']}**: "
                f"{row['reason']} |"
            )
        for i, n in enumerate(row["numbers"]):
            what = row["quantity"] if i == 0 else ""
            if len(row["numbers"]) > 1:
                what += ("<br>" if what else "") + f"`{n['observable']}`"
            if n["repeats"]:
                what += f" (follows from {' and '.join(n['repeats'])}: judged, not fitted)"
            verdict = f"**{row['verdict']}**" if i == 0 else ""
            lines.append(
                f"| {row['id'] if i == 0 else ''} | {what} | {n['paper_text']}{_unit(n)} "
                f"| {_value(n['model'])} | {_error(n)} | {n['tolerance']} | {n['verdict']} "
                f"| {verdict} |"
            )
    return lines


def words_markdown(record: dict) -> list[str]:
    """How the paper's words became claims, and its quotes."""
    lines = ["| row | the paper's words | read as |", "| --- | --- | --- |"]
    for row in record["rows"]:
        read = "; ".join(n["words"] for n in row["numbers"] if n["words"])
        if row["quote"]:
            lines.append(f'| {row["id"]} | "{row["quote"]}" | {read} |')
    return lines


def drag_markdown(meanings: dict) -> list[str]:
    d, strokes = meanings["draws"], _strokes(meanings)
    lines = [
        f"Row V12, the paper's C_D test ({d['n']} draws of the foot's C_D ~ U({d['low']:g}, "
        f"{d['high']:g}), seed {d['seed']}): the coefficient of variation (%) of each "
        'candidate meaning of its "net drag", per stroke. The paper says "<2%".',
        "",
    ]
    rows = [(e["cv_pct"], e["description"]) for e in meanings["meanings"].values()]
    return lines + _stroke_table_markdown(strokes, rows, 2)


def fits_markdown(record: dict) -> list[str]:
    """Each recorded fit's verdict on every row, beside the configuration's."""
    fits = record["fits"]
    if not fits:
        return [NO_FITS]
    ids = [r["id"] for r in record["rows"]]
    lines = [
        "| targets | objective | reading | rows reproduced | " + " | ".join(ids) + " |",
        "| --- | --- | --- | --- |" + " --- |" * len(ids),
    ]
    mark = {"reproduced": "yes", "off": "off", "not reproducible": "n/a"}
    config = {r["id"]: r["verdict"] for r in record["rows"]}
    lines.append(
        f"| the configuration | | | {record['counts']['reproduced']} / "
        f"{record['counts']['comparable']} | " + " | ".join(mark[config[i]] for i in ids) + " |"
    )
    for f in fits:
        lines.append(
            f"| {f['targets']} | {f['objective'].replace('_', ' ')} | {f['reading']} "
            f"| {f['counts']['reproduced']} / {f['counts']['comparable']} | "
            + " | ".join(mark[f["verdicts"][i]] for i in ids)
            + " |"
        )
    return lines


def validation_markdown(record: dict) -> str:
    lines = [
        "# Every result the paper prints, beside the model",
        "",
        f"Produced by `{record['command']}` in {record['seconds']:.1f} s. Tolerance: "
        f"{record['tolerance']}; a bound or a range counts from its edge. A row is "
        "reproduced when every one of its numbers is (docs/reproduction.md)."
        + _fitted_note(record),
        "",
        "**" + counts_sentence(record["counts"]) + ".**",
        "",
    ]
    lines += table_markdown(record)
    lines += ["", "## The paper's words and how they are read", ""]
    lines += words_markdown(record)
    lines += ["", '## What the C_D test\'s "net drag" may mean', ""]
    lines += drag_markdown(record["drag_meanings"])
    lines += ["", '## What row V4\'s "peak" may mean', ""]
    lines += peak_markdown(record["peak_meanings"])
    lines += ["", "## Every fit `frogswim calibrate` offers", ""]
    lines += fits_markdown(record)
    return "\n".join(lines) + "\n"
