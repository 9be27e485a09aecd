"""The README's figure: the learned stroke against the grid optimum and the live frogs, as a
Mermaid chart (GitHub draws it; no image file to commit), from a run's `evaluation.json`.

    python benchmarks/readme_figure.py runs/ppo_peak_velocity

The run is the Quickstart's (`frogswim train ... && frogswim evaluate RUN`); the chart's bars
are the episode returns `frogswim evaluate` reports: PPO's deterministic stroke, the best
constant stroke of the 33 x 33 x 21 grid, and each live frog's mean stroke. Prints the
Markdown block to paste between the README's `<!-- figure -->` markers.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def chart(evaluation: dict) -> str:
    labels = ["grid optimum", "PPO (learned)"] + [f"frog {f['frog']}" for f in evaluation["frogs"]]
    values = [evaluation["optimum"]["reward"], evaluation["learned"]["reward"]]
    values += [f["reward"] for f in evaluation["frogs"]]
    top, name = 1.1 * max(values), evaluation["reward"].replace("_", " ")
    return "\n".join(
        [
            "```mermaid",
            "xychart-beta",
            f'    title "{name} of one stroke from rest, by stroke"',
            "    x-axis [" + ", ".join(f'"{label}"' for label in labels) + "]",
            f'    y-axis "{name} (m/s)" 0 --> {top:.2f}',
            "    bar [" + ", ".join(f"{v:.3f}" for v in values) + "]",
            "```",
        ]
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run", type=Path, help="a run folder that frogswim evaluate has seen")
    args = parser.parse_args()
    print(chart(json.loads((args.run / "evaluation.json").read_text())))


if __name__ == "__main__":
    main()
