"""A stroke's result does not depend on how its batch is split among threads: the chunks
are contiguous blocks of strokes, each integrated on its own, and without fastmath a stroke
gives the same bits in the vectorized loop and in the scalar one (docs/numerics.md §3, §9)."""

import numba
import numpy as np
import pytest

from frog_env.model import SUMMARY_FIELDS

THREADS = sorted({1, numba.config.NUMBA_NUM_THREADS})


def _bits(result):
    return {name: np.asarray(result[name]).tobytes() for name in SUMMARY_FIELDS}


@pytest.mark.skipif(len(THREADS) < 2, reason="one thread only on this machine")
@pytest.mark.parametrize("own_parameters", [False, True])
def test_results_are_bit_identical_across_thread_counts_and_scheduling(model, own_parameters):
    rng = np.random.default_rng(27)
    n = 301  # above integrator.PARALLEL_MIN_STROKES, and split unevenly
    strokes = (rng.uniform(0.0, 0.8, n), rng.uniform(0.0, 60.0, n), rng.uniform(-0.5, 0.5, n))
    params = {"foot.length": rng.uniform(0.03, 0.045, n)} if own_parameters else None
    runs = []
    for threads in THREADS:
        for chunk_size in (0, 1, 7):  # numba's static split, and dynamic chunks
            numba.set_num_threads(threads)
            previous = numba.set_parallel_chunksize(chunk_size)
            try:
                runs.append(_bits(model.simulate(*strokes, series=False, params=params)))
            finally:
                numba.set_parallel_chunksize(previous)
                numba.set_num_threads(THREADS[-1])
    assert all(run == runs[0] for run in runs[1:])
    # The first strokes alone (the ahead-of-time serial path of a single env step).
    for i in range(3):
        alone = model.simulate(
            *(s[i] for s in strokes),
            series=False,
            params=None if params is None else {"foot.length": params["foot.length"][i]},
        )
        for name in SUMMARY_FIELDS:
            batch = np.frombuffer(runs[0][name], dtype=np.float64)[i]
            assert np.asarray(alone[name]).tobytes() == batch.tobytes(), name


def test_the_parallel_kernel_opens_one_parallel_region_per_call(model):
    """numba makes a parallel region of every array expression in a parallel function, and
    each region wakes the threads (45-100 us under passive waiting, docs/numerics.md §9):
    the kernel's parallel build must hold its loop over chunks alone. Compiled afresh here,
    since a build loaded from numba's cache carries no diagnostics."""
    from frog_env.kernel import integrator

    model.simulate(np.full(64, 0.4), np.full(64, 20.0), np.zeros(64), series=False)
    fresh = numba.njit(parallel=True)(integrator._integrate_strokes)
    n = integrator.PARALLEL_MIN_STROKES
    p_values, lp_values = model._kernel_params
    strokes = (np.full(n, 0.4), np.full(n, 20.0), np.zeros(n), np.zeros(n))
    fresh(*strokes, p_values, lp_values, None, None, model.steps, False, False, 2)
    diagnostics = fresh.overloads[fresh.signatures[0]].metadata["parfor_diagnostics"]
    assert len(diagnostics.get_parfors()) == 1
