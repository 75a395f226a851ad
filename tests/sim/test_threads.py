"""The batch kernel's threads never start numba's threading layer.

Regression: starting it (``numba.get_num_threads()``) pinned its thread count for the process,
and a process pool that sets NUMBA_NUM_THREADS=1 while spawning its workers then made every
later numba compilation fail ("Cannot set NUMBA_NUM_THREADS to a different value once the
threads have been launched") — seen only with a cold numba cache, i.e. on a fresh machine.
"""

from __future__ import annotations

import os
import subprocess
import sys

CODE = """
import os
import lfckit
lfckit.simulate("paper-case2-integral", store=False)
os.environ["NUMBA_NUM_THREADS"] = "1"   # what a process pool does while it spawns workers
from numba import njit

@njit
def f(x):
    return x + 1

assert f(1) == 2
"""


def test_simulate_leaves_numba_threading_layer_alone(tmp_path):
    env = {
        k: v for k, v in os.environ.items() if k not in ("NUMBA_NUM_THREADS", "LFCKIT_NUM_THREADS")
    }
    env["NUMBA_CACHE_DIR"] = str(tmp_path)  # cold cache: everything compiles
    r = subprocess.run(
        [sys.executable, "-c", CODE], env=env, capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr[-2000:]
