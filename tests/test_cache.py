"""Start-up: a light `import frog_env`, the compiled code cached outside the package (or in
memory where nothing is writable), one compile across processes, `frogswim warmup`."""

import os
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from filelock import FileLock

import frog_env
from frog_env.compile import jit

PROBE = """
from frog_env.compile.jit import njit


@njit
def twice(x):
    return 2.0 * x
"""
CALL_PROBE = """
import frog_env._probe, frog_env.compile.jit
assert frog_env._probe.twice(1.5) == 3.0
print(*frog_env.compile.jit.compile_counts())
"""


def _python(code, env=None, cwd=None, **kwargs):
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", **(env or {})}
    return subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True, text=True, **kwargs
    )


def _package_copy(tmp_path, probe=False):
    """A copy of the package in tmp_path (imported first by subprocesses run from there)."""
    copy = tmp_path / "frog_env"
    shutil.copytree(
        Path(frog_env.__file__).parent, copy, ignore=shutil.ignore_patterns("__pycache__")
    )
    if probe:
        (copy / "_probe.py").write_text(PROBE)
    return copy


def _files(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_import_frog_env_loads_neither_the_compiler_nor_torch_nor_ray():
    code = (
        "import sys, frog_env, gymnasium as gym; gym.spec('FrogSwim-v0'); "
        "print(*sorted(m for m in ('numba', 'scipy.integrate', 'torch', 'ray', "
        "'stable_baselines3', 'frog_env.model') if m in sys.modules))"
    )
    out = _python(code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == []


@pytest.mark.slow
def test_without_a_writable_cache_it_compiles_in_memory_with_one_warning(tmp_path, model):
    copy = _package_copy(tmp_path)
    (tmp_path / "a_file").write_text("")
    before = _files(copy)
    for path in [copy, *copy.rglob("*")]:
        path.chmod(path.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    try:
        code = (  # 64 strokes: the threaded kernel, compiled (not ahead of time)
            "import frog_env; res = frog_env.load_model().simulate([0.8] * 64, 60.0, 0.2); "
            "print(frog_env.__file__); print(repr(float(res.peak_velocity[-1])))"
        )
        # A cache folder inside a file cannot be created, even by root.
        out = _python(
            code, env={"NUMBA_CACHE_DIR": str(tmp_path / "a_file" / "cache")}, cwd=tmp_path
        )
    finally:
        for path in [copy, *copy.rglob("*")]:
            path.chmod(path.stat().st_mode | stat.S_IWUSR)
    assert out.returncode == 0, out.stderr
    file, peak = out.stdout.split()
    assert Path(file).parent == copy
    assert float(peak) == float(model.simulate(0.8, 60.0, 0.2).peak_velocity)
    assert out.stderr.count("cannot write the numba cache folder") == 1
    assert "NUMBA_CACHE_DIR" in out.stderr
    assert _files(copy) == before


@pytest.mark.slow
def test_the_cache_is_outside_the_package_and_one_process_compiles(tmp_path):
    copy = _package_copy(tmp_path, probe=True)
    before = _files(copy)
    env = {"XDG_CACHE_HOME": str(tmp_path / "xdg")}  # numba's user-wide cache folder
    env = {k: v for k, v in {**os.environ, **env}.items() if k != "NUMBA_CACHE_DIR"}
    cache = tmp_path / "xdg" / "numba" / jit.cache_dir().name
    cache.mkdir(parents=True)
    lock = FileLock(cache / "compile.lock")
    with lock:  # another process compiling: a cache miss waits for it
        waiting = subprocess.Popen(
            [sys.executable, "-c", CALL_PROBE],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        time.sleep(5.0)
        assert waiting.poll() is None
    out, err = waiting.communicate(timeout=60)
    assert waiting.returncode == 0, err
    assert out.split() == ["1", "0"]  # compiled, loaded
    assert any(p.suffix == ".nbi" for p in cache.iterdir())
    with lock:  # a cache hit does not wait (env as is: _python would put NUMBA_CACHE_DIR back)
        loaded = subprocess.run(
            [sys.executable, "-c", CALL_PROBE],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert loaded.returncode == 0, loaded.stderr
    assert loaded.stdout.split() == ["0", "1"]
    assert _files(copy) == before


@pytest.mark.slow
def test_after_warmup_the_public_calls_compile_nothing():
    warm = subprocess.run(
        [sys.executable, "-m", "frog_env.cli", "warmup"], capture_output=True, text=True
    )
    assert warm.returncode == 0, warm.stderr
    assert str(jit.cache_dir()) in warm.stdout
    code = (
        "import gymnasium as gym, frog_env, frog_env.compile.jit as jit\n"
        "m = frog_env.load_model(); m.simulate(0.3, 20.0); m.simulate([0.3] * 500, 20.0)\n"
        "e = gym.make('FrogSwim-v0'); e.reset(seed=1); e.step(e.action_space.sample())\n"
        "v = gym.make_vec('FrogSwim-v0', 300, vectorization_mode='vector_entry_point')\n"
        "v.reset(seed=1); v.step(v.action_space.sample())\n"
        "print(*jit.compile_counts())"
    )
    out = _python(code)
    assert out.returncode == 0, out.stderr
    compiled, loaded = map(int, out.stdout.split())
    assert compiled == 0 and loaded >= 4


def test_a_fresh_install_steps_the_env_without_compiling(tmp_path):
    """With an empty cache, a single env's make, reset and steps, and a small `simulate`,
    run the ahead-of-time kernels: numba is not even imported, nothing is compiled, nothing
    written to the cache."""
    code = (
        "import sys, gymnasium as gym, frog_env, frog_env.compile.jit as jit\n"
        "e = gym.make('FrogSwim-v0', reward='efficiency', strokes=3, glide_duration=0.1)\n"
        "e.reset(seed=1)\n"
        "for _ in range(3): e.step(e.action_space.sample())\n"
        "frog_env.load_model().simulate([0.3, 0.6], 20.0)\n"
        "print('numba' in sys.modules)\n"
        "print(*jit.compile_counts())"
    )
    cache = tmp_path / "cache"
    out = _python(code, env={"NUMBA_CACHE_DIR": str(cache)})
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "0", "0"]
    assert not any(p.suffix in (".nbi", ".nbc") for p in cache.rglob("*"))


def test_the_numba_internals_the_cache_uses_are_there():
    """frog_env.compile.cache keys numba's cache by all compiled sources through these
    internals (numba has no public way to); numba is pinned below its next minor release,
    and this test names each, so that an upgrade that moves one fails here, loudly."""
    import inspect

    import numba
    from numba.core import caching, compiler_lock
    from numba.misc import appdirs

    for name in ("_SourceFileBackedLocatorMixin", "_CacheLocator", "CompileResultCacheImpl"):
        assert isinstance(getattr(caching, name), type), name
    assert {"get_cache_path", "get_source_stamp", "from_function"} <= set(
        dir(caching._CacheLocator)
    )
    assert caching.CompileResultCacheImpl._locator_classes  # replaced by ours
    for method in ("load_overload", "save_overload", "disable"):
        assert callable(getattr(caching.FunctionCache, method)), method
    assert list(inspect.signature(caching.FunctionCache.__init__).parameters) == ["self", "py_func"]
    assert "_index_path" in inspect.getsource(caching.IndexDataCacheFile.__init__)
    assert "self._cache_file = IndexDataCacheFile" in inspect.getsource(caching.Cache.__init__)
    dispatcher = numba.njit(lambda x: x)
    assert dispatcher._cache is not None and callable(dispatcher.compile)  # what we replace
    assert hasattr(compiler_lock.global_compiler_lock, "__enter__")
    assert callable(appdirs.AppDirs)
    pyproject = (Path(frog_env.__file__).parents[1] / "pyproject.toml").read_text()
    major, minor = map(int, numba.__version__.split(".")[:2])
    assert f'"numba>=0.59,<{major}.{minor + 1}"' in pyproject


@pytest.mark.slow
def test_an_empty_xdg_cache_home_is_not_the_current_folder(tmp_path):
    code = "from frog_env.compile.cache import cache_dir; print(cache_dir())"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    for xdg, root in (("", Path.home() / ".cache"), ("relative", Path.home() / ".cache")):
        out = _python(code, env={**env, "XDG_CACHE_HOME": xdg}, cwd=tmp_path)
        assert out.returncode == 0, out.stderr
        assert Path(out.stdout.strip()).parent == root / "numba"
    out = _python(code, env={**env, "XDG_CACHE_HOME": str(tmp_path / "xdg")}, cwd=tmp_path)
    assert Path(out.stdout.strip()).parent == tmp_path / "xdg" / "numba"


@pytest.mark.slow
def test_a_damaged_cache_is_compiled_again_and_replaced_with_one_warning(tmp_path):
    """Truncated or junk cache files (index and data): the next process compiles, warns once
    and writes the cache anew; the one after loads it."""
    _package_copy(tmp_path, probe=True)
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    first = _python(CALL_PROBE, env=env, cwd=tmp_path)
    assert first.returncode == 0 and first.stdout.split() == ["1", "0"], first.stderr
    files = [p for p in (tmp_path / "cache").rglob("*") if p.suffix in (".nbi", ".nbc")]
    assert {p.suffix for p in files} == {".nbi", ".nbc"}
    for damage in (lambda b: b[: len(b) // 2], lambda b: b"junk" * 10):
        for path in files:
            path.write_bytes(damage(path.read_bytes()))
        again = _python(CALL_PROBE, env=env, cwd=tmp_path)
        assert again.returncode == 0, again.stderr
        assert again.stdout.split() == ["1", "0"]  # compiled, its result right
        assert again.stderr.count("is damaged") == 1 and "Traceback" not in again.stderr
        loaded = _python(CALL_PROBE, env=env, cwd=tmp_path)
        assert loaded.stdout.split() == ["0", "1"] and loaded.stderr == ""


@pytest.mark.slow
def test_a_full_cache_disk_compiles_in_memory_with_one_warning(tmp_path):
    """The cache folder exists but no file can grow (a full disk, injected as a file-size
    limit of 0 in the child): the process compiles in memory and warns once."""
    import resource

    _package_copy(tmp_path, probe=True)
    code = CALL_PROBE.replace(
        "assert", "import frog_env.model; frog_env.load_model().simulate([0.5] * 64, 20.0); assert"
    )
    out = _python(
        code,
        env={"NUMBA_CACHE_DIR": str(tmp_path / "cache")},
        cwd=tmp_path,
        preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (0, 0)),
    )
    assert out.returncode == 0, out.stderr
    assert out.stderr.count("cannot write the numba cache folder") == 1, out.stderr
    assert "Traceback" not in out.stderr
    assert not any(p.stat().st_size for p in (tmp_path / "cache").rglob("*") if p.is_file())
