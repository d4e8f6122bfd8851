"""Every shipped scenario is consistent: its parts exist, its parameters validate, its loop
periods are whole numbers of physics steps, and its node parameters build."""

import pytest

from quad_core.params import ParameterError
from quad_lab.core.lockstep import _steps
from quad_lab.core.scenarios import SCENARIOS, get_scenario
from quad_lab.node_params import node_parameters


@pytest.mark.parametrize('name', sorted(SCENARIOS))
@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_scenario_builds_node_parameters(name, mode):
    s = get_scenario(name)
    params = node_parameters(s, mode)
    assert set(params) == {'plant', 'position_controller', 'attitude_controller'}
    assert params['attitude_controller']['mode'] == mode
    assert params['attitude_controller']['rate_hz'] == s.inner_rate_hz
    _steps(1.0 / s.outer_rate_hz, s.physics_dt, 'outer loop')
    _steps(1.0 / s.inner_rate_hz, s.physics_dt, 'inner loop')


def test_a_loop_period_that_is_not_a_whole_number_of_steps_is_refused():
    with pytest.raises(ParameterError, match='not a whole number of physics steps'):
        _steps(0.0015, 0.001, 'inner loop')


def test_unknown_scenario_names_the_known_ones():
    with pytest.raises(ParameterError, match='known: demo'):
        get_scenario('nope')
