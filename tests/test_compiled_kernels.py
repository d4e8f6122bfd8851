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
from quad_lab.core import montecarlo as mc
from quad_lab.core.scenarios import get_scenario
from quad_core import compiled
s = get_scenario(sys.argv[1])
arrays = mc.run_chunk(s, s.outer, s.inner, mc.draw(12, 3), 3, 0, sys.argv[3], duration_s=float(sys.argv[2]))
print(json.dumps({'compiled': compiled.COMPILED, **{k: v.tolist() for k, v in arrays.items()}}))
"""


def fly_chunk(scenario: str, mode: str, duration: float, jit: bool) -> dict:
    env = dict(os.environ, QUAD_JIT='1' if jit else '0')
    argv = [sys.executable, '-c', CHUNK, scenario, str(duration), mode]
    out = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    if not jit:
        assert 'kernels run as Python' in out.stderr  # and it says so, once
        assert out.stderr.count('kernels run as Python') == 1
    return json.loads(out.stdout)


@pytest.mark.skipif(
    not compiled.COMPILED,
    reason='numba is not installed: there is no compiled kernel to compare with its Python source',
)
# paper001: the batch kernels; demo: the PD laws of one vehicle, with the trigger's timing in
# event mode; paper000: its own cascade on the shared kernels.
@pytest.mark.parametrize(
    'scenario, mode', [('paper001', 'periodic'), ('demo', 'periodic'), ('demo', 'event'), ('paper000', 'event')]
)
def test_a_chunk_flies_the_same_compiled_and_as_python(scenario, mode):
    fast, slow = fly_chunk(scenario, mode, 0.6, True), fly_chunk(scenario, mode, 0.6, False)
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


@pytest.mark.skipif(not compiled.COMPILED, reason='numba is not installed: nothing compiled to compare')
def test_ground_contact_compiled_is_its_python_source():
    # No scenario's chunk rests on the ground, so the contact kernel is compared directly: columns
    # above the plane, landing gently tilted and yawed, crashing too fast, crashing too tilted.
    from quad_plant.core.ground import resolve_contact

    rng = np.random.default_rng(4)
    xt = rng.normal(size=(13, 4))
    xt[2] = [0.3, -0.01, -0.02, -0.01]
    xt[5] = [0.0, -0.5, -3.0, -0.2]
    for b, (tilt, yaw) in enumerate([(0.1, 0.5), (0.2, -2.0), (0.1, 1.0), (1.4, 0.0)]):
        half = 0.5 * np.array([tilt, yaw])
        xt[6:10, b] = [np.sin(half[0]) * np.cos(half[1]), 0.0, np.cos(half[0]) * np.sin(half[1]), np.cos(half).prod()]
    out = {}
    for name, fn in (('compiled', resolve_contact), ('python', resolve_contact.py_func)):
        x, crashed, impact = xt.copy(), np.zeros(4, bool), np.empty((4, 2))
        out[name] = (fn(x, crashed, 2.0, 1.0, impact), x, crashed, impact)
    (any_c, x_c, crashed_c, impact_c), (any_p, x_p, crashed_p, impact_p) = out['compiled'], out['python']
    assert any_c and any_p and list(crashed_c) == list(crashed_p) == [False, False, True, True]
    np.testing.assert_allclose(x_c, x_p, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(impact_c, impact_p, rtol=1e-12, atol=1e-15)
    assert x_c[2, 1] == 0.0 and np.allclose(x_c[6:8, 1], 0.0)  # landed: on the plane, levelled
    assert np.array_equal(x_c[:, 0], xt[:, 0])  # above the plane: untouched
