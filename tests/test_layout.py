"""Summaries and channels travel by name: their order in `frog_env.kernel.fields` is free."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import frog_env
from frog_env.kernel import fields as layout

STROKES = np.array([[0.6, 0.2, 0.8], [40.0, 55.0, 0.0], [0.1, -0.3, 0.0], [0.2, 0.0, 0.4]])

RUN = """
import sys
import numpy as np
import frog_env
from frog_env.kernel import fields as layout
print(frog_env.__file__)
print(",".join(layout.SUMMARIES))
strokes = np.load(sys.argv[1])
model = frog_env.load_model()
out = {}
for work in (True, False):
    res = model.simulate(*strokes, work=work)
    out.update({f"{work}_{name}": np.asarray(res[name]) for name in res.keys()})
np.savez(sys.argv[2], **out)
"""


def _results(model, strokes):
    out = {}
    for work in (True, False):
        res = model.simulate(*strokes, work=work)
        out.update({f"{work}_{name}": np.asarray(res[name]) for name in res.keys()})
    return out


@pytest.mark.slow
def test_reordered_summaries_and_channels_give_the_same_results(tmp_path, model):
    """A copy of the package with SUMMARY_FIELDS and CHANNEL_FIELDS reversed (compiled
    afresh: kernel/fields.py is in the cache's digest) returns the same bits for every field."""
    shutil.copytree(
        Path(frog_env.__file__).parent,
        tmp_path / "frog_env",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    path = tmp_path / "frog_env" / "kernel" / "fields.py"
    source = path.read_text()
    for names, fields in (("SUMMARIES", "SUMMARY_FIELDS"), ("CHANNELS", "CHANNEL_FIELDS")):
        line = f"{names} = tuple({fields})"
        assert source.count(line) == 1
        source = source.replace(line, f"{fields} = dict(reversed({fields}.items()))\n{line}")
    path.write_text(source)
    np.save(tmp_path / "strokes.npy", STROKES)
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    printed = subprocess.run(
        [sys.executable, "-c", RUN, str(tmp_path / "strokes.npy"), str(tmp_path / "out.npz")],
        cwd=tmp_path,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    assert Path(printed[0]).is_relative_to(tmp_path)  # the copy ran
    assert tuple(printed[1].split(",")) == layout.SUMMARIES[::-1]
    reordered, here = np.load(tmp_path / "out.npz"), _results(model, STROKES)
    assert set(reordered.files) == set(here)
    for name, values in here.items():
        np.testing.assert_array_equal(reordered[name], values, err_msg=name)
