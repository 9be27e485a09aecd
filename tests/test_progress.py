"""Progress (frog_env.progress): shown on a terminal, silent when piped or with --quiet.

The commands are run on a pseudo-terminal, as a user's shell runs them, and with pipes, as
a script or CI does: a bar or a stage line must appear on the first and never in the second.
"""

import fcntl
import io
import os
import re
import select
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest

from frog_env import progress
from frog_env.cli import main
from frog_env.cli.parser import build_parser

ROOT = Path(__file__).resolve().parent.parent
# A stage line ends in " ..."; a tqdm bar shows "NN%|"; SB3's rich bar draws with "━".
PROGRESS = re.compile(r"( \.\.\.$|\d+%\||━)", re.M)


class Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture
def auto():
    progress.configure(None)
    yield
    progress.configure(None)


def test_shown_only_when_stderr_is_a_terminal(monkeypatch, auto):
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert not progress.enabled()
    monkeypatch.setattr(sys, "stderr", Terminal())
    assert progress.enabled()
    progress.configure(False)
    assert not progress.enabled()
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    progress.configure(True)
    assert progress.enabled()


def test_stage_lines_and_bars_on_a_terminal_only(monkeypatch, auto):
    for stream, shown in ((Terminal(), True), (io.StringIO(), False)):
        monkeypatch.setattr(sys, "stderr", stream)
        with progress.stage("grid optimum"):
            time.sleep(0.01)
        assert list(progress.bar(range(3), desc="maps")) == [0, 1, 2]
        progress.note("one line")
        text = stream.getvalue()
        if shown:
            assert re.search(r"^grid optimum \.\.\.\ngrid optimum: \d+\.\d s\n", text)
            assert "maps" in text and "one line\n" in text
        else:
            assert text == ""


def test_a_failed_stage_says_nothing_more(monkeypatch, auto):
    monkeypatch.setattr(sys, "stderr", Terminal())
    with pytest.raises(ValueError), progress.stage("fit"):
        raise ValueError("bad")
    assert sys.stderr.getvalue() == "fit ...\n"


def test_every_command_takes_quiet():
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices  # argparse keeps them there only
    for name, command in commands.items():
        assert any("--quiet" in a.option_strings for a in command._actions), name


def test_quiet_silences_a_command_on_a_terminal(monkeypatch, tmp_path, auto):
    for quiet in (False, True):
        stream = Terminal()
        monkeypatch.setattr(sys, "stderr", stream)
        argv = ["animate", "--trans", "0.4", "--rot", "30", "--frames", "2"]
        argv += ["--out", str(tmp_path / f"{quiet}.gif")]
        assert main(argv + ["--quiet"] * quiet) == 0
        assert bool(PROGRESS.search(stream.getvalue())) is not quiet, stream.getvalue()
    assert progress.enabled()  # --quiet holds for its own command only


def test_progress_imports_nothing_heavy():
    code = (
        "import sys, frog_env.progress; print(sorted({'tqdm', 'numba', 'torch'} & {*sys.modules}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# --- the commands, on a pseudo-terminal and piped -----------------------------------------


def _command(argv):
    return [sys.executable, "-m", "frog_env.cli", *argv]


def _environment():
    return {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "100", "TERM": "xterm"}


def on_terminal(argv, cwd, timeout=240.0) -> tuple[str, float]:
    """Run `frogswim argv` with stdin, stdout and stderr on a pseudo-terminal until the
    first progress appears (then it is stopped) or it exits; its output so far, and the
    seconds it took to show progress."""
    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    start = time.perf_counter()
    proc = subprocess.Popen(
        _command(argv), stdin=slave, stdout=slave, stderr=slave, cwd=cwd, env=_environment()
    )
    os.close(slave)
    chunks = []
    try:
        while time.perf_counter() - start < timeout:
            ready, _, _ = select.select([master], [], [], 0.5)
            if ready:
                try:
                    data = os.read(master, 65536)
                except OSError:  # EIO: the terminal's other end is closed, the command ended
                    break
                if not data:
                    break
                chunks.append(data)
                if PROGRESS.search(b"".join(chunks).decode(errors="replace").replace("\r\n", "\n")):
                    break
            elif proc.poll() is not None:
                break
    finally:
        seconds = time.perf_counter() - start
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        os.close(master)
    return b"".join(chunks).decode(errors="replace").replace("\r\n", "\n"), seconds


def piped(argv, cwd, seconds: float) -> tuple[str, int | None]:
    """Run `frogswim argv` with stdout and stderr piped, until it exits or for `seconds`; its
    output so far and its exit code (None if it was stopped)."""
    proc = subprocess.Popen(
        _command(argv),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        cwd=cwd,
        env=_environment(),
    )
    try:
        out, _ = proc.communicate(timeout=seconds)
        code = proc.returncode
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        code = None
    return out.decode(errors="replace"), code


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A finished training run of 512 steps, of a reward without a gradient optimum (so
    that its evaluation takes seconds)."""
    folder = tmp_path_factory.mktemp("progress")
    config = (ROOT / "frog_env" / "configs" / "ppo_peak_velocity.yaml").read_text()
    config = config.replace("reward: peak_velocity", "reward: target_speed")
    (folder / "tiny.yaml").write_text(config)
    subprocess.run(
        _command(["train", "--config", "tiny.yaml", "--timesteps", "512", "--out", "run"]),
        cwd=folder,
        env=_environment(),
        check=True,
        capture_output=True,
    )
    return folder


# Small settings; OUT is a folder (or file) of each run's own.
COMMANDS = {
    "evaluate": ["evaluate", "run"],
    "biology": ["biology", "--grid", "5", "5", "3", "--replicates", "20", "--out", "OUT"],
    "optimize": ["optimize", "--reward", "peak_velocity", "--starts", "1"],
    "reproduce": ["reproduce", "--n", "5", "--draws", "2", "--out", "OUT"],
    "sweep": ["sweep", "--n", "5", "--out", "OUT"],
    "calibrate": ["calibrate", "--starts", "1"],
    "sensitivity": ["sensitivity", "--stroke", "pure_rotation", "--draws", "0"],
    "train": ["train", "--config", "tiny.yaml", "--timesteps", "512", "--out", "OUT"],
    "animate": ["animate", "--trans", "0.4", "--rot", "30", "--out", "OUT.gif"],
    "codesign": ["codesign", "--reward", "peak_velocity", "--stroke-grid", "3", "3", "3"]
    + ["--out", "OUT"],
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(COMMANDS))
def test_progress_on_a_terminal_and_none_when_piped(name, tiny_run):
    def argv(out):
        return [a.replace("OUT", f"{name}_{out}") for a in COMMANDS[name]]

    shown, seconds = on_terminal(argv("terminal"), tiny_run)
    assert PROGRESS.search(shown), f"no progress on a terminal from frogswim {name}:\n{shown}"
    # Piped, for twice as long as the terminal took to show progress (or to the end).
    quiet, code = piped(argv("piped"), tiny_run, 2 * seconds + 5)
    # It ran, and ran well (a result table may say "error" of its own numbers).
    assert code in (0, None) and "Traceback" not in quiet and "error:" not in quiet, quiet
    assert not PROGRESS.search(quiet), f"progress when piped from frogswim {name}:\n{quiet}"


@pytest.mark.slow
def test_the_install_says_when_it_compiles_with_its_output_hidden(tmp_path):
    """pip hides a build's stdout and stderr: the two lines around the kernels' compile reach
    the terminal all the same (a pseudo-terminal here, the build's output sent nowhere)."""
    import pty

    build = [sys.executable, "setup.py", "-q", "build_ext"]
    build += ["--build-lib", str(tmp_path / "lib"), "--build-temp", str(tmp_path / "temp")]
    pid, terminal = pty.fork()
    if pid == 0:  # the build, with the pseudo-terminal as its controlling terminal
        nowhere = os.open(os.devnull, os.O_WRONLY)
        os.dup2(nowhere, 1)
        os.dup2(nowhere, 2)
        os.chdir(ROOT)
        os.execv(sys.executable, build)
    chunks = []
    while True:
        try:
            data = os.read(terminal, 65536)
        except OSError:  # EIO: the build ended
            break
        if not data:
            break
        chunks.append(data)
    _, status = os.waitpid(pid, 0)
    os.close(terminal)
    shown = b"".join(chunks).decode(errors="replace").replace("\r\n", "\n")
    assert os.waitstatus_to_exitcode(status) == 0
    assert shown.splitlines() == [
        "frog_env: compiling the ahead-of-time kernels (a minute or two) ...",
        "frog_env: ahead-of-time kernels built",
    ]
    assert list((tmp_path / "lib" / "frog_env" / "compile").glob("_precompiled*.so"))
