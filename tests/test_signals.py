"""Ctrl-C and SIGTERM at any moment of a `frogswim` process: during its imports, during its
work, and after its output, as it exits. Each is one line and exit 130 or 143. The moment is
made deterministic by a stall injected with a `sitecustomize` (an import that blocks, or an
exit handler that does), and the signal is sent once the stall has begun."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import frog_env

SITE = """
import atexit, importlib.abc, os, sys, time

STALL, MARK = os.environ["FROG_TEST_STALL"], os.environ["FROG_TEST_MARK"]



def stall():
    open(MARK, "w").close()
    time.sleep(float(os.environ.get("FROG_TEST_SLEEP", "30")))


class Stall(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name == STALL:
            sys.meta_path.remove(self)
            stall()
        return None


if STALL == "exit":
    atexit.register(stall)  # registered first: runs last, as the interpreter exits
else:
    sys.meta_path.insert(0, Stall())
"""
LINES = {signal.SIGINT: "frogswim: interrupted\n", signal.SIGTERM: "frogswim: terminated\n"}


def as_from_a_terminal():
    """A child's SIGINT as a terminal gives it (`preexec_fn`): a test run started in the
    background (`cmd &` in a script) ignores SIGINT, and its children would inherit that."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _frogswim_stalled(tmp_path, stall, argv):
    (tmp_path / "sitecustomize.py").write_text(SITE)
    mark = tmp_path / "stalled"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(tmp_path), str(Path(frog_env.__file__).parents[1])]),
        "FROG_TEST_STALL": stall,
        "FROG_TEST_MARK": str(mark),
    }
    proc = subprocess.Popen(
        [sys.executable, "-m", "frog_env.cli", *argv],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=as_from_a_terminal,
    )
    for _ in range(600):
        if mark.exists() or proc.poll() is not None:
            break
        try:
            proc.wait(0.1)
        except subprocess.TimeoutExpired:
            pass
    assert mark.exists(), proc.communicate()
    return proc


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize(
    "stall",
    ["gymnasium", "frog_env.cli.commands", "exit"],
    ids=["importing frog_env", "importing the cli", "after the output"],
)
def test_a_signal_at_any_moment_is_one_line_and_its_exit_code(tmp_path, stall, sig):
    proc = _frogswim_stalled(tmp_path, stall, ["stroke", "--trans", "0.5", "--rot", "30"])
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert (proc.returncode, err) == (128 + sig, LINES[sig])
    if stall == "exit":
        assert "peak_velocity" in out  # the command's work was done and printed
    else:
        assert out == ""


def test_an_ignored_sigint_stays_ignored(tmp_path):
    """A caller that ignores SIGINT (a background job of a script) keeps it ignored."""
    (tmp_path / "sitecustomize.py").write_text(SITE)
    code = (
        "import signal, subprocess, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); "
        "sys.exit(subprocess.call([sys.executable, '-m', 'frog_env.cli', 'stroke', "
        "'--trans', '0.5', '--rot', '30'], stdout=subprocess.DEVNULL))"
    )
    mark = tmp_path / "stalled"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(tmp_path), str(Path(frog_env.__file__).parents[1])]),
        "FROG_TEST_STALL": "frog_env.cli.commands",
        "FROG_TEST_MARK": str(mark),
        "FROG_TEST_SLEEP": "2",
    }
    proc = subprocess.Popen([sys.executable, "-c", code], env=env, start_new_session=True)
    while not mark.exists() and proc.poll() is None:
        try:
            proc.wait(0.1)
        except subprocess.TimeoutExpired:
            pass
    os.killpg(proc.pid, signal.SIGINT)  # the whole group, as a terminal's Ctrl-C
    assert proc.wait(timeout=60) == 0
