"""`frogswim`: the command line of frog_env.

    frogswim stroke --trans 0.8 --rot 60 [--phase 0.2] [--v0 0] [--json] [--series s.csv]
    frogswim animate --trans 0.8 --rot 60 [--phase 0.2] --out stroke.gif
    frogswim configs [NAME]

Bad arguments and inputs print one line, ``frogswim: error: ...``, and exit with code 2;
all of them are checked before the first file is written. Ctrl-C prints
``frogswim: interrupted`` and exits with 130 (SIGTERM: ``frogswim: terminated``, 143). Every
file is written through `frog_env.io`, so an interrupted command leaves no truncated file.
"""

from __future__ import annotations

import importlib.util
import os
import signal
import sys
import threading

from .. import progress
from ..config import ConfigError
from .checks import UsageError
from .parser import build_parser

__all__ = ["UsageError", "build_parser", "main"]

EXIT_USAGE = 2


EXIT_INTERRUPTED = 128 + signal.SIGINT


EXIT_TERMINATED = 128 + signal.SIGTERM


# The optional extras of pyproject.toml, with the modules each provides (import names).
EXTRAS = {
    "analysis": ("sklearn",),
    "agents": ("stable_baselines3", "torch", "tensorboard", "rich"),
    "experiments": ("ray",),
}


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that temporary files are removed on the way out."""


def _terminate(signum, frame):
    raise Terminated


def missing_extra(extras: tuple[str, ...]) -> str | None:
    """The first of `extras` whose modules are not all installed, or None."""
    for extra in extras:
        if any(importlib.util.find_spec(module) is None for module in EXTRAS[extra]):
            return extra
    return None


def extra_of(module: str) -> str | None:
    """The extra that installs the top-level module `module`, if any."""
    return next((extra for extra, modules in EXTRAS.items() if module in modules), None)


def _error(message: str) -> int:
    print("frogswim: error: " + " ".join(str(message).split()), file=sys.stderr)
    return EXIT_USAGE


def _stopped(exc: BaseException) -> int:
    """The one line and exit code of a Ctrl-C (130) or a SIGTERM (143)."""
    if isinstance(exc, KeyboardInterrupt):
        print("frogswim: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    print("frogswim: terminated", file=sys.stderr)
    return EXIT_TERMINATED


def _signal_behind(exc: BaseException | None) -> BaseException | None:
    """The KeyboardInterrupt or Terminated that `exc` was raised from, if any (pybind11
    modules, such as matplotlib's contourpy, turn one raised during their import into an
    ImportError; Ray's compiled calls into a SystemError)."""
    while exc is not None:
        if isinstance(exc, (KeyboardInterrupt, Terminated)):
            return exc
        exc = exc.__cause__ or exc.__context__
    return None


def _stop_at_once(signum, frame):
    """After the command's work (its files written, its output printed): the one line and
    the exit code, at once, whatever the interpreter is doing on its way out."""
    sys.stdout.flush()
    os.write(
        2, b"frogswim: interrupted\n" if signum == signal.SIGINT else b"frogswim: terminated\n"
    )
    os._exit(128 + signum)


def _handle(signum: int, handler) -> None:
    """Set `handler` for `signum`, unless the caller has it ignored (nohup, `cmd &`)."""
    if signal.getsignal(signum) is not signal.SIG_IGN:
        signal.signal(signum, handler)


def main(argv: list[str] | None = None) -> int:
    """The command of `argv` (default: the process's arguments, as the `frogswim` program,
    which then answers a signal with one line at any moment, its exit included)."""
    in_main_thread = threading.current_thread() is threading.main_thread()
    program = argv is None and in_main_thread
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    if in_main_thread:  # during the work, a signal unwinds it: temporaries are removed
        _handle(signal.SIGINT, signal.default_int_handler)
        _handle(signal.SIGTERM, _terminate)
    try:
        code = _run(argv)
    except (KeyboardInterrupt, Terminated) as exc:  # also one arriving as _run returns
        code = _stopped(exc)
    finally:
        if program:
            _handle(signal.SIGINT, _stop_at_once)
            _handle(signal.SIGTERM, _stop_at_once)
        elif in_main_thread:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
    if program and code in (EXIT_INTERRUPTED, EXIT_TERMINATED):
        # Stopped by a signal: its line is out, every file is whole; leave without the
        # interpreter's teardown, where threads of libraries (Ray) may abort.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def _run(argv: list[str] | None) -> int:
    try:
        args = build_parser().parse_args(argv)
        progress.configure(False if args.quiet else None)
        extra = missing_extra(getattr(args, "extras", ()))
        if extra:
            return _error(
                f"frogswim {args.command} needs the {extra} extra: pip install 'frog_env[{extra}]'"
            )
        args.func(args)
    except (KeyboardInterrupt, Terminated) as exc:
        return _stopped(exc)
    except ModuleNotFoundError as exc:
        extra = extra_of((exc.name or "").partition(".")[0])
        hint = f"pip install 'frog_env[{extra}]'" if extra else "install it"
        return _error(f"{exc.name} is not installed ({hint})")
    except (ImportError, SystemError) as exc:
        # A signal, or a failed allocation, inside C code comes wrapped in one of these: an
        # extension's import (pybind11) or a compiled call (Ray's, numba's parallel kernel).
        signal_exc = _signal_behind(exc)
        if signal_exc is not None:
            return _stopped(signal_exc)
        if isinstance(exc.__cause__ or exc.__context__, MemoryError):
            return _error(f"out of memory ({exc.__cause__ or exc.__context__})")
        raise
    except (UsageError, ConfigError, ValueError) as exc:
        return _error(str(exc))
    except MemoryError as exc:
        return _error(f"out of memory{f' ({exc})' if str(exc) else ''}")
    except OSError as exc:
        return _error(f"{exc.filename}: {exc.strerror}" if exc.filename else str(exc))
    finally:
        progress.configure(None)
    return 0
