"""numba's dispatchers for `frog_env.compile.jit.njit`, with an on-disk cache keyed by every module
frog_env compiles from. Imported, with numba, by the first compiled call (frog_env.compile.jit).

numba keys a function's cache on the source of its own file only, so a cached kernel keeps
stale code of an equation edited in another module (numba issue #1833: the kernel compiles
the equations of several modules, and the env's bookkeeping compiles the glide). Here the
cache of every function is keyed by one digest of all of
`frog_env.compile.sources.COMPILED_MODULES`: an edit to any of them recompiles everything
once, and never runs stale code.

Where the cache lives: `$NUMBA_CACHE_DIR/frog_env-<digest>` if that variable is set, else
numba's user-wide cache folder (`~/.cache/numba/frog_env-<digest>` on Linux, or
`$XDG_CACHE_HOME/numba/...` where that is an absolute path, as the XDG spec says). Nothing
is written into the package's folder, so a read-only install works and `pip uninstall`
leaves nothing behind; installs with the same sources share one cache. If the folder cannot
be written (or fills up), the process compiles in memory, with one warning; a damaged cache
file (truncated, say) is compiled again and replaced, with one warning.

numba has no public way to key a cache by other files than a function's own, so this
module uses numba's cache internals (`caching._CacheLocator`, `FunctionCache`, ...) and
sets `dispatcher._cache`; pyproject.toml pins numba below its next minor release, and
tests/test_cache.py names each internal used, so that an upgrade fails loudly.

The first compile of a kernel is serialised across processes by a lock file in that folder:
N processes starting on a cold cache compile once, and the others load the result.
"""

import os
import sys
import tempfile
import warnings
from pathlib import Path

import numba
from filelock import FileLock
from numba.core import caching
from numba.core.compiler_lock import global_compiler_lock
from numba.misc.appdirs import AppDirs

from .sources import sources_digest


def _user_cache_root() -> Path:
    """numba's user-wide cache folder; on Linux `$XDG_CACHE_HOME/numba` only where that is
    an absolute path (the XDG spec: an empty or relative one is ignored), else
    `~/.cache/numba` (numba's own AppDirs would take an empty one as the current folder)."""
    if sys.platform.startswith("linux"):
        xdg = os.environ.get("XDG_CACHE_HOME", "")
        return (Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache") / "numba"
    return Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)


def cache_dir() -> Path:
    """The folder of the compiled code of these sources (it may not exist yet)."""
    root = Path(numba.config.CACHE_DIR) if numba.config.CACHE_DIR else _user_cache_root()
    return root.absolute() / f"frog_env-{_DIGEST[:16]}"


def _writable_cache_dir() -> Path | None:
    """`cache_dir()`, created, or None (with a warning) if it cannot be written."""
    path = cache_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError as exc:
        warnings.warn(
            f"frog_env: cannot write the numba cache folder {path} ({exc.strerror}); "
            "compiling in memory, in every process. Set NUMBA_CACHE_DIR to a writable "
            "folder to compile once.",
            RuntimeWarning,
            stacklevel=2,
        )
        return None
    return path


class _Locator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """Every function in `_CACHE_DIR`, its source stamp the digest of all sources."""

    def __init__(self, py_func, py_file):
        self._py_file, self._lineno = py_file, py_func.__code__.co_firstlineno

    def get_cache_path(self):
        return str(_CACHE_DIR)

    def get_source_stamp(self):
        return _DIGEST

    @classmethod
    def from_function(cls, py_func, py_file):
        return cls(py_func, py_file)  # the folder is checked once, by `_writable_cache_dir`


class _CacheImpl(caching.CompileResultCacheImpl):
    _locator_classes = [_Locator]


_WARNED: set[str] = set()


def _warn_once(kind: str, message: str) -> None:
    if kind not in _WARNED:
        _WARNED.add(kind)
        warnings.warn(message, RuntimeWarning, stacklevel=3)


class FunctionCache(caching.FunctionCache):
    """numba's cache; a miss takes the compile lock (held until the outermost compile ends,
    see `_serialised`) and looks again, since another process may have just compiled it. A
    damaged file is a miss whose index is removed (the compile then writes a new one); a
    failed write leaves this function compiled in memory."""

    _impl_class = _CacheImpl

    def load_overload(self, sig, target_context):
        cres = self._load_or_forget(sig, target_context)
        if cres is None and not _COMPILE_LOCK.is_locked:
            _COMPILE_LOCK.acquire()
            cres = self._load_or_forget(sig, target_context)
        return cres

    def _load_or_forget(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001 - any damage: compile, then replace the file
            _warn_once(
                "damaged",
                f"frog_env: a numba cache file in {_CACHE_DIR} is damaged "
                f"({type(exc).__name__}: {str(exc)[:80]}); compiling again and replacing it",
            )
            Path(self._cache_file._index_path).unlink(missing_ok=True)
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except OSError as exc:
            _warn_once(
                "unwritable",
                f"frog_env: cannot write the numba cache folder {_CACHE_DIR} "
                f"({exc.strerror or exc}); compiling in memory in this process. Free space "
                "there, or set NUMBA_CACHE_DIR to another folder.",
            )
            self.disable()


def _serialised(dispatcher):
    """`dispatcher.compile` releasing the compile lock its cache misses take, once the
    outermost compile (the one that compiles the callees too) returns or fails. numba's own
    compiler lock is taken first, so that threads of one process take the two in one order."""
    compile_one = dispatcher.compile

    def compile(sig):
        with global_compiler_lock:
            outermost = not _COMPILE_LOCK.is_locked
            try:
                return compile_one(sig)
            finally:
                if outermost and _COMPILE_LOCK.is_locked:
                    _COMPILE_LOCK.release()

    dispatcher.compile = compile
    return dispatcher


_DIGEST = sources_digest()
_CACHE_DIR = _writable_cache_dir()
_COMPILE_LOCK = None


def _new_compile_lock() -> None:
    global _COMPILE_LOCK
    _COMPILE_LOCK = FileLock(_CACHE_DIR / "compile.lock", thread_local=False)


if _CACHE_DIR is not None:
    _new_compile_lock()
    if hasattr(os, "register_at_fork"):  # a lock object must not cross a fork (filelock)
        os.register_at_fork(after_in_child=_new_compile_lock)


def make_dispatcher(func, options: dict):
    """`numba.njit(**options)(func)`, cached in `cache_dir()` (in memory if it is not
    writable); the plain function under NUMBA_DISABLE_JIT."""
    dispatcher = numba.njit(**options)(func)
    if numba.config.DISABLE_JIT:
        return dispatcher
    if _CACHE_DIR is not None:
        dispatcher._cache = FunctionCache(dispatcher.py_func)  # what cache=True would set
        _serialised(dispatcher)
    return dispatcher


def cache_in_use() -> Path | None:
    """The cache folder compiled code goes to, or None where it compiles in memory."""
    return _CACHE_DIR
