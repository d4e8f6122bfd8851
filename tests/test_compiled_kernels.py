"""The compiled kernels (quad_core.compiled) fly exactly what their Python source flies: a Monte
Carlo chunk with numba and the same chunk with QUAD_JIT=0 give the same numbers."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from quad_core import compiled

CHUNK = """
import json, sys
from quad_bringup.core import montecarlo as mc
from quad_bringup.core.scenarios import get_scenario
from quad_core import compiled
s = get_scenario(sys.argv[1])
arrays = mc.run_chunk(s, s.outer, s.inner, mc.draw(12, 3), 3, 0, duration_s=float(sys.argv[2]))
print(json.dumps({'compiled': compiled.COMPILED, **{k: v.tolist() for k, v in arrays.items()}}))
"""


def fly_chunk(scenario: str, duration: float, jit: bool) -> dict:
    env = dict(os.environ, QUAD_JIT='1' if jit else '0')
    out = subprocess.run(
        [sys.executable, '-c', CHUNK, scenario, str(duration)], capture_output=True, text=True, env=env, timeout=600
    )
    assert out.returncode == 0, out.stderr[-2000:]
    if not jit:
        assert 'kernels run as Python' in out.stderr  # and it says so, once
        assert out.stderr.count('kernels run as Python') == 1
    return json.loads(out.stdout)


@pytest.mark.skipif(
    not compiled.COMPILED,
    reason='numba is not installed: there is no compiled kernel to compare with its Python source',
)
@pytest.mark.parametrize('scenario', ['paper001', 'demo'])
def test_a_chunk_flies_the_same_compiled_and_as_python(scenario):
    fast, slow = fly_chunk(scenario, 0.6, True), fly_chunk(scenario, 0.6, False)
    assert fast.pop('compiled') and not slow.pop('compiled')
    assert fast.keys() == slow.keys()
    for key in fast:
        a, b = np.array(fast[key], float), np.array(slow[key], float)
        # The same operations in the same order on IEEE doubles; sin and cos may differ between
        # numba's and numpy's implementations by an ulp, hence not bit for bit.
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12, equal_nan=True), key
    assert np.all(np.array(fast['tracking_rms_m']) > 0)


def test_without_numba_a_kernel_is_its_python_function():
    from quad_plant.core.dynamics import rk4_columns

    assert callable(rk4_columns.py_func)
    xt = np.zeros((13, 2))
    xt[9] = 1.0
    wrench, none = np.array([[9.81, 0, 0, 0], [0, 0, 0, 0]]), np.zeros((2, 3))
    consts = np.ones((16, 2))
    consts[8:14] = 0.0  # no drag
    consts[15] = 9.81  # gravity; mass 1: the first hovers, the second falls
    lowest = rk4_columns.py_func(xt, wrench, none, none, consts, 1e-3, 100)
    assert xt[2, 0] == pytest.approx(0.0, abs=1e-12)
    assert lowest == xt[2, 1] == pytest.approx(-0.5 * 9.81 * 0.1**2, rel=1e-9)
