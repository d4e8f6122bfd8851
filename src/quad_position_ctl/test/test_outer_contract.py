"""Every registered outer controller and reference through its interface (docs/architecture.md:
one interface per kind of part, a contract test runs every part)."""

import numpy as np
import pytest

from quad_core.params import ParameterError
from quad_core.rotations import euler_to_rotmat
from quad_core.state import Measurement
from quad_core.testing import hover_measurement, perturbed_measurement, retune_problems, schema_problems
from quad_core.vehicles import PAPER002, VEHICLES
from quad_position_ctl.core.base import make_outer, outer_registry
from quad_position_ctl.core.references import REFERENCES, make_reference

OUTER = sorted(outer_registry())


def test_registry_holds_the_paper_002_and_baseline_controllers():
    for name in ('pd', 'rct002', 'rct002_nominal', 'hinf001', 'rise000', 'afdsc003'):
        assert name in OUTER


@pytest.mark.parametrize('name', OUTER)
@pytest.mark.parametrize('vehicle', sorted(VEHICLES))
def test_outer_controller_holds_hover_with_the_hover_thrust(name, vehicle):
    v = VEHICLES[vehicle]
    ctl = make_outer(name, v, period=0.02, batch=2)
    ref = make_reference('hover', {'position': (0.0, 0.0, 1.0)}).sample(0.0)
    meas = hover_measurement(2)
    ctl.reset(meas, ref)
    for _ in range(5):
        sp = ctl.update(meas, ref)
    assert sp.shape == (2, 4)
    assert np.allclose(sp[:, :3], 0.0, atol=1e-9)
    assert np.allclose(sp[:, 3], v.hover_thrust, rtol=1e-9)


@pytest.mark.parametrize('name', OUTER)
def test_outer_controller_rows_are_independent_and_finite(name):
    ctl_b = make_outer(name, PAPER002, period=0.02, batch=3)
    ref = make_reference('helix').sample(2.0)
    meas = perturbed_measurement(3)
    ctl_b.reset(meas, ref)
    sp_b = ctl_b.update(meas, ref)
    assert np.all(np.isfinite(sp_b))
    for row in range(3):
        one = make_outer(name, PAPER002, period=0.02, batch=1)
        m1 = Measurement(
            0.0,
            meas.position[row : row + 1],
            meas.velocity[row : row + 1],
            meas.quat[row : row + 1],
            meas.omega[row : row + 1],
        )
        one.reset(m1, ref)
        assert np.allclose(one.update(m1, ref), sp_b[row : row + 1])


@pytest.mark.parametrize('name', sorted(REFERENCES))
def test_reference_derivatives_are_analytic(name):
    ref = make_reference(name)
    h = 1e-5
    for t in (0.5, 3.0, 7.3, 31.0):
        if name == 'step' and abs(t - 1.0) < 0.1:
            continue
        a, b, c = ref.sample(t - h), ref.sample(t), ref.sample(t + h)
        assert np.allclose((c.position - a.position) / (2 * h), b.velocity, atol=1e-5)
        assert np.allclose((c.velocity - a.velocity) / (2 * h), b.acceleration, atol=1e-4)


@pytest.mark.parametrize('kind,registry', [('outer', outer_registry()), ('reference', REFERENCES)])
def test_every_parameter_is_described_and_bounded_gains_refuse_negatives(kind, registry):
    problems = [line for name, part in registry.items() for line in schema_problems(f'{kind} {name}', part)]
    assert not problems, '\n'.join(problems)


def test_unknown_names_fail_with_the_known_ones():
    with pytest.raises(ParameterError, match=r'known: .*rct002'):
        make_outer('nope', PAPER002)
    with pytest.raises(ParameterError, match='known'):
        make_reference('nope')


LIMITED = [
    n
    for n in OUTER
    if {'max_tilt', 'min_thrust_ratio'} <= set(outer_registry().get_class(n).Params.__dataclass_fields__)
]


@pytest.mark.parametrize('name', LIMITED)
@pytest.mark.parametrize('yaw', [0.0, 0.9])
def test_tilt_saturates_at_max_tilt_along_the_error(name, yaw):
    # 500 m behind the reference in x: the loop asks for all the tilt it may have, toward +x.
    ctl = make_outer(name, PAPER002, {'max_tilt': 0.3}, period=0.02)
    ref = make_reference('hover', {'position': (500.0, 0.0, 1.0), 'yaw': yaw}).sample(0.0)
    meas = hover_measurement(1)
    meas.quat[:] = [0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)]
    ctl.reset(meas, ref)
    roll, pitch, sp_yaw, thrust = ctl.update(meas, ref)[0]
    body_z = euler_to_rotmat(np.array([roll, pitch, sp_yaw]))[:, 2]
    # Saturated, not beyond. rct002 maps tilts to angles to first order (paper 002's theta = u_x):
    # at this yaw 1.1e-3 rad off the exact tilt and 3.5e-3 off the exact direction.
    first_order = name.startswith('rct002')
    assert np.arccos(body_z[2]) == pytest.approx(0.3, abs=2e-3 if first_order else 1e-9)
    assert body_z[0] > 0.29 and abs(body_z[1]) < (5e-3 if first_order else 1e-9)  # toward world +x
    assert thrust > 0


@pytest.mark.parametrize('name', LIMITED)
def test_thrust_never_drops_below_the_floor(name):
    # 20 m above the reference: the loop wants to fall, the floor keeps min_thrust_ratio of hover.
    ctl = make_outer(name, PAPER002, {'min_thrust_ratio': 0.4}, period=0.02)
    ref = make_reference('hover', {'position': (0.0, 0.0, 1.0)}).sample(0.0)
    meas = hover_measurement(1, z=21.0)
    ctl.reset(meas, ref)
    for _ in range(3):
        sp = ctl.update(meas, ref)[0]
    assert sp[3] == pytest.approx(0.4 * PAPER002.hover_thrust, rel=1e-9)


def _drive_outer(ctl, n):
    """n samples on inputs fixed by the sample index (so two controllers see the same ones)."""
    ref = make_reference('helix').sample
    out = []
    for _ in range(n):
        k = getattr(ctl, 'test_step', 0)
        ctl.test_step = k + 1
        out.append(ctl.update(perturbed_measurement(2, seed=k), ref(0.02 * k)).copy())
    return out


@pytest.mark.parametrize('name', OUTER)
def test_outer_controller_takes_every_live_parameter(name):
    """ros2 param set on a running node calls retune(): every field that acts on a fresh
    controller must act on a running one, and retuning to the same values changes nothing."""
    cls = outer_registry().get_class(name)

    def make(params):
        ctl = cls(PAPER002, params, 0.02, batch=2)
        ctl.reset(perturbed_measurement(2, seed=99), make_reference('helix').sample(0.0))
        return ctl

    params = make_outer(name, PAPER002).p
    assert retune_problems(make, params, _drive_outer) == []


@pytest.mark.parametrize('name', sorted(REFERENCES))
def test_reference_takes_every_live_parameter(name):
    cls = REFERENCES.get_class(name)

    def run(ref, n):
        k0 = getattr(ref, 'test_step', 0)
        ref.test_step = k0 + n
        samples = [ref.sample(0.1 * k) for k in range(k0, k0 + n)]
        return [np.concatenate([s.position, s.velocity, s.acceleration, [s.yaw]]) for s in samples]

    assert retune_problems(cls, make_reference(name).p, run) == []
