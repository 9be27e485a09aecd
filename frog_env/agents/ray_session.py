"""The Ray of `frogswim experiment` (docs/scaling.md): a local one of its own (or a cluster
joined by address) listening on 127.0.0.1 alone, its dashboard off unless asked for, the
command's own signal handlers kept, and a watchdog process that ends every process the
command started in Ray once the command ends, however it ends (SIGKILL included)."""

from __future__ import annotations

import contextlib
import logging
import os
import resource
import signal
import subprocess
import sys
import threading

from .run_config import RunConfigError

# Trials pass Ray only their small parameters and metrics (models go to disk), so a local Ray's
# object store is kept small: Ray's default (30 % of memory) is mapped into every worker, which
# fails under an address-space cap (`ulimit -v`) and leaves the driver waiting for ever.
LOCAL_OBJECT_STORE_BYTES = 256 * 2**20
# Below this address-space cap Ray 2.61's processes crash in C++ (SIGABRT or SIGSEGV, beyond
# Python's reach) instead of raising: measured to start at 4.1 GB and crash at 3.6 GB.
RAY_ADDRESS_SPACE_FLOOR = 4 * 10**9
# Ray's switch for a machine-local Ray (its default on macOS and Windows): the node's address
# is 127.0.0.1, and its servers (GCS, raylet, workers, agents) listen there alone. Read once,
# when Ray is first imported.
LOCAL_ONLY = ("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")


@contextlib.contextmanager
def ray_session(address: str | None, num_cpus: int | None, dashboard: bool):
    """Ray, started (or joined) for the block, and shut down after it."""
    if not address:
        os.environ.setdefault(*LOCAL_ONLY)
    import ray

    cap = resource.getrlimit(resource.RLIMIT_AS)[0]
    if cap != resource.RLIM_INFINITY and cap < RAY_ADDRESS_SPACE_FLOOR:
        raise RunConfigError(
            f"Ray needs an address space of at least {RAY_ADDRESS_SPACE_FLOOR / 1e9:.0f} GB, and "
            f"ulimit -v allows {cap / 1e9:.2f} GB; raise the cap to run an experiment"
        )
    # Ray's driver installs its own SIGTERM handler, which aborts the process, and Tune turns
    # Ctrl-C into a stop that looks like an end: the command's own handlers are kept, so a
    # signal ends it with one line, Tune's state kept for the rerun to resume.
    os.environ["TUNE_DISABLE_SIGINT_HANDLER"] = "1"
    in_main = threading.current_thread() is threading.main_thread()
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)} if in_main else {}
    # "local": a new Ray of our own, even where another runs (ray.init would join it).
    try:
        ray.init(
            address=address or "local",
            num_cpus=num_cpus,
            **({} if address else {"object_store_memory": LOCAL_OBJECT_STORE_BYTES}),
            include_dashboard=dashboard,
            **({"dashboard_host": "127.0.0.1"} if dashboard else {}),
            ignore_reinit_error=True,
            log_to_driver=False,
            logging_level=logging.WARNING,  # no "Started a local Ray instance" line
        )
    except Exception as exc:  # Ray raises bare Exception when its node does not come up
        lines = str(exc).strip().splitlines() or [type(exc).__name__]
        raise RunConfigError(
            f"Ray did not start ({lines[-1][:160]!r}); it needs several GB of address space "
            "(ulimit -v) and memory"
        ) from None
    for signum, handler in handlers.items():
        if handler is not None:
            signal.signal(signum, handler)
    if not address and ray.util.get_node_ip_address() != "127.0.0.1":
        print(
            "frogswim: warning: Ray was imported before the experiment began (or "
            f"{LOCAL_ONLY[0]} is set), so its servers listen on every interface",
            file=sys.stderr,
        )
    watchdog = None if address else _watch_session()
    try:
        yield
    finally:
        ray.shutdown()
        if watchdog is not None:
            watchdog.kill()
            watchdog.wait()


# Run by the watchdog: while the command (its parent) runs, note its descendants (Ray's
# daemons, agents and workers) and their Ray session; once it ends, however it ends, end them
# and every other process of that session (the agents and workers would live on).
WATCHDOG = r"""
import os, re, signal, sys, time
import psutil
signal.signal(signal.SIGINT, signal.SIG_IGN)
parent = psutil.Process(int(sys.argv[1]))
seen, sessions = {}, set()
while True:
    try:
        if parent.status() == psutil.STATUS_ZOMBIE:
            break
        for p in parent.children(recursive=True):
            if p.pid == os.getpid():
                continue
            seen[p.pid] = p
            sessions.update(re.findall(r"session_[0-9_-]+", " ".join(p.cmdline())))
    except psutil.NoSuchProcess:
        if not parent.is_running():
            break
    except psutil.Error:
        pass
    time.sleep(0.3)
for _ in range(3):
    found = list(seen.values())
    for p in psutil.process_iter():
        try:
            if p.pid != os.getpid() and any(s in " ".join(p.cmdline()) for s in sessions):
                found.append(p)
        except psutil.Error:
            pass
    for p in found:
        try:
            if p.is_running():
                p.kill()
        except psutil.Error:
            pass
    time.sleep(0.5)
"""


def _watch_session() -> subprocess.Popen:
    """A watchdog process that ends this command's Ray processes once the command ends."""
    return subprocess.Popen(
        [sys.executable, "-c", WATCHDOG, str(os.getpid())],
        stdin=subprocess.DEVNULL,
        start_new_session=True,  # a Ctrl-C or a kill of the command's group leaves it be
    )


def check_reachable(address: str) -> None:
    """A one-line error if nothing listens at a Ray address HOST:PORT (Ray itself retries
    for minutes); `auto` and `ray://` addresses are left to Ray."""
    import socket

    if address == "auto" or "://" in address:
        return
    host, _, port = address.rpartition(":")
    try:
        socket.create_connection((host, int(port)), timeout=10).close()
    except ValueError:
        raise RunConfigError(f"--address must be HOST:PORT (got {address!r})") from None
    except OSError as exc:
        raise RunConfigError(
            f"cannot reach a Ray cluster at {address} "
            f"({exc.strerror or exc}); start one with `ray start --head`"
        ) from None
