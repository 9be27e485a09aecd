"""A failed allocation, under an address-space cap in a child (`resource.setrlimit`), is a
MemoryError (one line from the command line), never a wrong result or a stray error."""

import subprocess
import sys

import pytest

CHILD = """
import resource, sys, numpy as np
import frog_env
model = frog_env.load_model()
model.simulate(np.full(256, 0.5), 30.0, series=False, work=False)  # the threaded kernel
status = open("/proc/self/status").read().split("VmSize:")[1].split()[0]
cap = int(status) * 1024 + int(float(sys.argv[2]) * 2**30)
resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
n = int(float(sys.argv[1]))
try:
    res = model.simulate(np.full(n, 0.5), 30.0, series=False, work=False)
except MemoryError as exc:
    print("MemoryError", exc)
else:
    expected = model.simulate(0.5, 30.0, series=False, work=False).peak_velocity
    print("result", bool(np.all(res.peak_velocity == expected)))
"""


@pytest.mark.slow
@pytest.mark.parametrize("strokes, headroom_gb", [(2e6, 0.9), (4e6, 1.5)])
def test_a_failed_allocation_in_the_threaded_kernel_is_a_memory_error(strokes, headroom_gb):
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(strokes), str(headroom_gb)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr[-1500:]
    verdict = out.stdout.split()
    assert verdict[0] == "MemoryError" or verdict == ["result", "True"], out.stdout
    if verdict[0] == "MemoryError":
        assert f"{int(strokes)}" in out.stdout  # names the batch size
