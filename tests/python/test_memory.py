"""A 200-revolution run's arrays reach Python without a second copy."""

import subprocess
import sys

PROBE = r"""
import resource
import numpy, pandas, linkdyn
def peak():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
before = peak()
run = linkdyn.run(set={"simulation.cycles": 200})
data = sum(a.nbytes for a in run.timeseries.values())
after_run = peak()
frame = run.to_pandas()
after_frame = peak()
print(data, after_run - before, after_frame - after_run)
"""


def test_a_200_revolution_run_is_not_copied_twice():
    # A fresh process: the peak resident size is its own.
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    data, run_growth, frame_growth = map(int, out.stdout.split())
    assert data > 50e6, data  # 400 001 samples × 33 columns × 8 bytes ≈ 106 MB
    # The simulator's columns become the numpy arrays (measured: 1.41 × the data at the
    # peak, the rest being the integrator's and the summary's working vectors); one more
    # copy of the columns would make it at least 2 ×.
    assert run_growth < 1.7 * data, (run_growth / data, data)
    # The frame's columns are the same arrays (measured: no growth).
    assert frame_growth < 0.1 * data, (frame_growth / data, data)
