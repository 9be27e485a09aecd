"""The README's Quickstart, as a user runs it: its main job's commands, run twice in the same
folder, succeed both times, and the second run reuses the training run (what the README
says): the same policy, no second TensorBoard run, nothing mixed."""

import json
import os
import re
import shlex
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# Small settings in place of the shipped ones, appended to the README's own arguments.
SMALL = {"reproduce": ["--n", "5", "--draws", "2"], "train": ["--timesteps", "512"]}


def quickstart_steps() -> dict[str, list[str]]:
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"## Quickstart.*?```bash\n(.*?)```", readme, re.S).group(1)
    first = next(line for line in block.splitlines() if line.strip())
    steps = [shlex.split(part) for part in first.split("&&")]
    return {argv[1]: argv[1:] for argv in steps if argv[0] == "frogswim"}


def frogswim(argv, cwd) -> str:
    proc = subprocess.run(
        [sys.executable, "-m", "frog_env.cli", *argv],
        cwd=cwd,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


def test_the_quickstart_is_the_main_job():
    assert list(quickstart_steps()) == ["reproduce", "train", "evaluate", "biology"]
    assert "--resume" in quickstart_steps()["train"]  # what makes it re-runnable


@pytest.mark.slow
def test_the_quickstart_runs_twice(tmp_path):
    steps = quickstart_steps()
    reproduce, train = steps["reproduce"] + SMALL["reproduce"], steps["train"] + SMALL["train"]
    run = tmp_path / train[train.index("--out") + 1]
    report = tmp_path / reproduce[reproduce.index("--out") + 1] / "report.json"
    reports, policies = [], []
    for _ in range(2):
        frogswim(reproduce, tmp_path)
        reports.append(json.loads(report.read_text())["targets"])
        frogswim(train, tmp_path)
        with zipfile.ZipFile(run / "model.zip") as saved:
            policies.append(saved.read("policy.pth"))
    assert reports[0] == reports[1]  # the report replaced, by the same
    assert policies[0] == policies[1]  # the finished run reused, not trained again
    assert sorted(p.name for p in (run / "tensorboard").iterdir()) == ["ppo_1"]
