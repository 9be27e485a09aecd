"""Outputs are complete or absent: atomic writes, kills at random moments, Ctrl-C, and every
argument checked before the first file is written."""

import json
import random
import shutil
import signal
import subprocess
import sys
import time

import pytest

from frog_env import io
from frog_env.cli import main

FROGSWIM = [sys.executable, "-m", "frog_env.cli"]


def as_from_a_terminal():
    """A child's SIGINT as a terminal gives it (`preexec_fn`): a test run started in the
    background (`cmd &` in a script) ignores SIGINT, and its children would inherit that."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_atomic_path_keeps_the_old_file_when_the_writer_fails(tmp_path):
    target = tmp_path / "table.csv"
    target.write_text("old, complete\n")
    with pytest.raises(RuntimeError), io.atomic_path(target) as tmp:
        tmp.write_text("new, half")
        raise RuntimeError("killed mid-write")
    assert target.read_text() == "old, complete\n"
    assert list(tmp_path.iterdir()) == [target]  # no temporary left behind
    io.write_text(target, "new\n")
    assert target.read_text() == "new\n" and (target.stat().st_mode & 0o777) == 0o644 & ~0o022


def test_write_json_refuses_nan_naming_the_key_and_keeps_the_old_file(tmp_path):
    target = tmp_path / "r.json"
    io.write_json(target, {"ok": 1})
    with pytest.raises(ValueError, match=r"r.json: strokes.1.glide is nan: not valid in JSON"):
        io.write_json(target, {"strokes": [{"glide": 1.0}, {"glide": float("nan")}]})
    assert json.loads(target.read_text()) == {"ok": 1}


def _sweep(out, n, **kwargs):
    return subprocess.Popen(
        [*FROGSWIM, "sweep", "--n", str(n), "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=as_from_a_terminal,
        **kwargs,
    )


@pytest.mark.slow
def test_killed_sweeps_leave_each_file_absent_old_or_new(tmp_path):
    """A sweep killed at random moments (SIGKILL, SIGTERM) over a previous run's folder: every
    file is then absent, the previous complete version, or the new complete one."""
    versions = {}
    for n in (5, 7):
        start = time.perf_counter()
        assert _sweep(tmp_path / f"ref{n}", n).wait() == 0
        duration = time.perf_counter() - start
        for path in (tmp_path / f"ref{n}").iterdir():
            versions.setdefault(path.name, set()).add(path.read_bytes())
    out = tmp_path / "out"
    shutil.copytree(tmp_path / "ref5", out)
    rng = random.Random(0)
    killed_temporaries = set()  # a SIGKILL leaves its temporary behind; later rounds see it
    for sig in (signal.SIGKILL, signal.SIGTERM) * 3:
        proc = _sweep(out, 7)
        time.sleep(rng.uniform(0.3, duration))
        proc.send_signal(sig)
        _, err = proc.communicate()
        if sig == signal.SIGTERM and proc.returncode != 0:
            assert (proc.returncode, err) in ((143, "frogswim: terminated\n"), (-sig, ""))
        for path in out.iterdir():
            if path.name.startswith("."):  # a temporary: only a SIGKILL leaves one
                assert ".tmp" in path.name
                if sig == signal.SIGKILL:
                    killed_temporaries.add(path.name)
                assert path.name in killed_temporaries, path.name
                continue
            assert path.read_bytes() in versions[path.name], path.name


def test_ctrl_c_is_one_line_and_exit_130(tmp_path):
    out = tmp_path / "out"
    proc = _sweep(out, 17)
    deadline = time.time() + 60
    while not out.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate()
    assert (proc.returncode, err) == (130, "frogswim: interrupted\n")


@pytest.mark.parametrize(
    "argv, message",
    [
        (["sweep", "--n", "5", "--phase", "0", "0"], "--phase 0 is given twice"),
        (["sweep", "--n", "5", "--phase", "0", "1.5"], "--phase must lie in [-1, 1] (got 1.5)"),
        (["reproduce", "--n", "5", "--draws", "0"], "argument --draws: must be >= 2 (got 0)"),
        (["reproduce", "--n", "5", "--draws", "-3"], "argument --draws: must be >= 2 (got -3)"),
        (["calibrate", "--starts", "-3"], "argument --starts: must be >= 1 (got -3)"),
        (
            ["train", "--config", "ppo_sprint", "--timesteps", "0"],
            "--timesteps: must be >= 1 (got 0)",
        ),
        (
            ["train", "--config", "ppo_sprint", "--timesteps", "-5"],
            "--timesteps: must be >= 1 (got -5)",
        ),
        (
            ["train", "--config", "ppo_sprint", "--seed", "1.5"],
            "--seed: must be an integer (got '1.5')",
        ),
    ],
)
def test_bad_arguments_write_nothing(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    out_flag = ["--out", str(out / "fits.json")] if argv[0] == "calibrate" else ["--out", str(out)]
    assert main(argv + out_flag) == 2
    err = capsys.readouterr().err
    assert err.startswith("frogswim: error: ") and err.count("\n") == 1 and message in err
    assert not out.exists()


def test_missing_extra_is_named_before_any_work(tmp_path, capsys, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "sklearn" else real(name, *a)
    )
    assert main(["reproduce", "--n", "5", "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err == (
        "frogswim: error: frogswim reproduce needs the analysis "
        "extra: pip install 'frog_env[analysis]'\n"
    )
    assert not (tmp_path / "out").exists()


def test_output_paths_of_the_wrong_kind(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    for argv, message in (
        (["animate", "--trans", "0.8", "--rot", "60", "--out", str(tmp_path)], "is a directory"),
        (["stroke", "--trans", "0.8", "--rot", "60", "--series", str(tmp_path)], "is a directory"),
        (["sweep", "--n", "5", "--out", str(tmp_path / "file")], "is a file; give a directory"),
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("frogswim: error: ") and err.count("\n") == 1 and message in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_stroke_json_is_strict_json_or_a_one_line_error(capsys):
    """JSON has no NaN: a stroke beyond the model's range is an error, never a bare NaN."""

    def strict(token):
        raise AssertionError(f"{token} in JSON output")

    for v0 in ("0", "200"):
        code = main(["stroke", "--trans", "0.8", "--rot", "60", "--v0", v0, "--json"])
        captured = capsys.readouterr()
        if code == 0:
            json.loads(captured.out, parse_constant=strict)
        else:
            assert code == 2 and captured.err.count("\n") == 1 and not captured.out


@pytest.mark.parametrize(
    "argv",
    [
        ["biology", "--out", "{bad}"],
        ["calibrate", "--out", "{bad}/fits.json"],
        ["sensitivity", "--stroke", "half_both", "--out", "{bad}"],
        ["sweep", "--n", "5", "--out", "{bad}"],
    ],
    ids=lambda argv: argv[0],
)
def test_an_unwritable_out_is_refused_before_any_work(tmp_path, capsys, monkeypatch, argv):
    """--out under a file: refused at once (the work is stubbed to fail if it starts)."""
    from frog_env.research import biology, calibration, sensitivity, sweeps

    for module, name in (
        (biology, "write_report"),
        (calibration, "calibrate"),
        (sensitivity, "sensitivity_table"),
        (sweeps, "sweep"),
    ):
        monkeypatch.setattr(module, name, lambda *a, **k: pytest.fail("worked before refusing"))
    (tmp_path / "a_file").write_text("")
    bad = str(tmp_path / "a_file" / "out")
    assert main([a.replace("{bad}", bad) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("frogswim: error: ") and err.count("\n") == 1
    assert f"{tmp_path / 'a_file'} is a file, not a folder" in err


def test_a_full_disk_names_the_file_not_its_temporary(tmp_path, capsys, monkeypatch):
    """ENOSPC comes without a file name (a full disk, faked by the flush failing)."""
    import errno
    import os

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    series = tmp_path / "s.csv"
    assert main(["stroke", "--trans", "0.5", "--rot", "30", "--series", str(series)]) == 2
    assert capsys.readouterr().err == f"frogswim: error: {series}: No space left on device\n"
    assert list(tmp_path.iterdir()) == []  # no temporary left behind


@pytest.mark.slow
def test_a_file_size_limit_names_the_file_and_leaves_none_half_written(tmp_path):
    """EFBIG ([Errno 27]) under a file-size limit in a child (RLIMIT_FSIZE): one line naming
    the target, never its hidden temporary; no truncated file."""
    import resource

    def limited():
        resource.setrlimit(resource.RLIMIT_FSIZE, (2000, 2000))

    out = tmp_path / "out"
    proc = subprocess.run(
        [*FROGSWIM, "sweep", "--n", "9", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=limited,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == f"frogswim: error: {out / 'sweep.csv'}: File too large\n"
    assert list(out.iterdir()) == []
