"""`njit`: numba's, with frog_env's options and cache (frog_env.compile.cache), made on first use.

Importing numba takes about half a second. Where the ahead-of-time kernels serve a process
(frog_env.compile.precompiled: a single env, batches of a few strokes), it never needs numba. So
until a compiled function is first called, `njit` hands out `LazyDispatcher` stand-ins, and
`prange` is one too. That first call makes every dispatcher (`make_all`) and puts each in the
place of its stand-in: in the package's modules, and in every namespace compiled code reads
names from (the compiled functions' globals, `frog_env.kernel.builds`' clones among them), so that
numba compiles against its own objects only. Under NUMBA_DISABLE_JIT, numba is imported at
once and `njit` returns the plain function.
"""

import os
import sys
import threading

# No fastmath flags: FMA contraction and reciprocal division would change the last bits
# differently in the kernel's vectorized loop over strokes and in its scalar one, and a stroke
# must give the same bits alone or in a batch (the vector env equals the single env).
OPTIONS = dict(nogil=True, error_model="numpy")
# LLVM vectorizes a loop that reads and writes several arrays only behind runtime checks that
# they do not overlap, and gives up past 128 of them (its default). The kernel's loop over
# strokes needs about 100 with shared parameters and over 200 with each stroke's own
# (docs/numerics.md §3): LLVM's own option, set for the process before anything compiles.
LLVM_OPTIONS = ("-vectorize-memory-check-threshold=1024",)
# numba's OpenMP threading layer (the default where libgomp loads) spins its idle threads
# at each barrier: where another process holds one of the cores, every batched call waits
# for the thread it preempted, 10-15x slower on 2 cores. Passive waiting costs a wake-up per
# parallel region, 45-100 us on the 2-core virtual machine, so the kernel's parallel build
# opens one region per call (docs/numerics.md §9). Read by libgomp when numba launches its
# threads; a value the user set is kept.
THREADING_ENVIRONMENT = {"OMP_WAIT_POLICY": "PASSIVE"}
PACKAGE = __package__.partition(".")[0]  # frog_env: the modules whose dispatchers are made


def disabled() -> bool:
    """Whether numba's JIT is off (NUMBA_DISABLE_JIT), read without importing numba unless
    the variable is set."""
    if "NUMBA_DISABLE_JIT" not in os.environ:
        return False
    import numba

    return bool(numba.config.DISABLE_JIT)


class LazyDispatcher:
    """A compiled function before numba is imported: calls and attributes (`signatures`,
    `stats`, `inspect_asm`, ...) go to its dispatcher, made by `make_all` on first use."""

    __slots__ = ("py_func", "options", "dispatcher")

    def __init__(self, py_func, options: dict):
        self.py_func, self.options, self.dispatcher = py_func, options, None

    def __call__(self, *args, **kwargs):
        return _made(self)(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__"):  # introspection (copy, inspect) must not import numba
            raise AttributeError(name)
        return getattr(_made(self), name)

    def __reduce__(self):  # pickled and copied as numba's dispatcher
        return _made(self).__reduce__()

    def __repr__(self):
        return f"<frog_env.compile.jit.LazyDispatcher {self.py_func.__qualname__}>"


class _LazyNumbaName:
    """A name of numba's (`prange`) for compiled code, put in place by `make_all`."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name


_WAITING: list[LazyDispatcher] = []
_MADE = disabled()
_MAKING = threading.RLock()  # one thread makes the dispatchers; njit waits for it


def _made(stand_in: LazyDispatcher):
    """The dispatcher of `stand_in`, made with every other one if it is not yet."""
    if stand_in.dispatcher is None:
        make_all()
    return stand_in.dispatcher


def make_all() -> None:
    """Import numba, make the dispatcher of every stand-in, and put the dispatchers (and
    numba's names) in the stand-ins' places (see the module doc)."""
    global _MADE
    with _MAKING:
        if _MADE:
            return
        _make_all()
        _MADE = True


def thread_count() -> int:
    """numba's thread count for a parallel call, its threads launched (on this first call)
    under `THREADING_ENVIRONMENT`."""
    for name, value in THREADING_ENVIRONMENT.items():
        os.environ.setdefault(name, value)
    import numba

    return numba.get_num_threads()


def out_of_memory(exc: BaseException) -> bool:
    """Whether a compiled parallel call failed for want of memory: an allocation inside
    numba's threads comes back as a SystemError whose chain holds the MemoryError."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, MemoryError):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _make_all() -> None:
    import llvmlite.binding
    import numba

    from .cache import make_dispatcher

    for option in LLVM_OPTIONS:
        llvmlite.binding.set_option("frog_env", option)

    for stand_in in _WAITING:
        stand_in.dispatcher = make_dispatcher(stand_in.py_func, stand_in.options)
    namespaces = [
        vars(module)
        for name, module in list(sys.modules.items())
        if name.startswith(f"{PACKAGE}.") and module is not None
    ]
    namespaces += [stand_in.py_func.__globals__ for stand_in in _WAITING]
    for namespace in namespaces:
        for name, value in list(namespace.items()):
            if isinstance(value, LazyDispatcher):
                namespace[name] = value.dispatcher
            elif isinstance(value, _LazyNumbaName):
                namespace[name] = getattr(numba, value.name)
    _WAITING.clear()


def njit(func=None, **options):
    """`numba.njit` with `OPTIONS` and the on-disk cache, made on first use; usable bare
    (`@njit`) or with options (`@njit(inline="always")`)."""

    def decorate(f):
        merged = {**OPTIONS, **options}
        with _MAKING:
            if not _MADE:
                stand_in = LazyDispatcher(f, merged)
                _WAITING.append(stand_in)
                return stand_in
        from .cache import make_dispatcher

        return make_dispatcher(f, merged)

    return decorate if func is None else decorate(func)


if _MADE:
    from numba import prange
else:
    prange = _LazyNumbaName("prange")


def compile_counts() -> tuple[int, int]:
    """(compiled, loaded from the cache) signatures, over every function of the package's
    imported modules ((0, 0) while numba is not imported)."""
    if not _MADE:
        return 0, 0
    from numba.core.registry import CPUDispatcher

    compiled = loaded = 0
    for name, module in list(sys.modules.items()):
        if name.startswith(f"{PACKAGE}.") and module is not None:
            for value in vars(module).values():
                if isinstance(value, CPUDispatcher):
                    compiled += sum(value.stats.cache_misses.values())
                    loaded += sum(value.stats.cache_hits.values())
    return compiled, loaded


def cache_dir():
    """The folder of the compiled code of these sources (it may not exist yet)."""
    from .cache import cache_dir

    return cache_dir()


def cache_in_use():
    """The cache folder compiled code goes to, or None where it compiles in memory."""
    from .cache import cache_in_use

    return cache_in_use()
