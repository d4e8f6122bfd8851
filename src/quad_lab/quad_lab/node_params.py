"""A scenario as the ROS parameters of each node: what ``./quad fly`` passes and what a launch
file or a user's ``--ros-args`` would set to get the same flight."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

from quad_attitude_ctl.core.base import inner_registry
from quad_attitude_ctl.core.triggers import TRIGGERS, make_trigger
from quad_core.params import ParameterError, build, fields_of
from quad_core.vehicles import PER_AXIS_SCALES
from quad_core.watchdog import COMMAND_TIMEOUT_S, heartbeat_problem
from quad_lab.core.scenarios import Scenario
from quad_plant.core.disturbances import DisturbanceParams, NoiseParams
from quad_plant.core.fallback import FallbackParams
from quad_plant.core.ground import GroundParams
from quad_position_ctl.core.base import outer_registry
from quad_position_ctl.core.references import REFERENCES

if TYPE_CHECKING:  # the sweep's Monte Carlo kernels are not needed to write a file
    from quad_lab.core.sweep import Point


def _typed(schema: type, values: dict, prefix: str) -> dict[str, Any]:
    """values validated against schema and typed the way ROS will declare them (floats stay floats)."""
    obj = build(schema, values, prefix)
    out = {}
    for f in fields_of(schema):
        if f.name not in values:
            continue
        v = getattr(obj, f.name)
        if isinstance(v, tuple):
            v = [float(x) for x in v]
        out[prefix + f.name] = v
    return out


def _scale_value(key: str, factor: Any) -> float | list[float]:
    """A vehicle scale factor as the plant declares it: per-axis keys take a list of 1 or 3."""
    if key not in PER_AXIS_SCALES:
        return float(factor)
    return [float(v) for v in factor] if isinstance(factor, (tuple, list)) else [float(factor)]


def node_parameters(s: Scenario, mode: str) -> dict[str, dict[str, Any]]:
    """{node name: {parameter: value}} for plant, position_controller and attitude_controller."""
    # Both modes name the scenario's event trigger and its tuned parameters: a live switch from
    # periodic to event then flies the tuned point, not the trigger's defaults.
    s.trigger_for(mode)  # refuses a mode that is neither, with its one line
    trigger, trigger_values = s.trigger_for('event')
    plant: dict[str, Any] = {
        'vehicle': s.vehicle,
        'physics_dt': float(s.physics_dt),
        'odom_rate_hz': float(s.odom_rate_hz),
        'initial_position': [float(v) for v in s.initial_position],
        'initial_yaw': float(s.initial_yaw),
        'seed': int(s.seed),
    }
    plant.update({f'scale.{k}': _scale_value(k, v) for k, v in s.uncertainty.items()})
    # The vehicle's own failsafe on a lost command stream is stated, not left to a default a
    # reader of the file cannot see (docs/failsafes.md, "The plant").
    plant['fallback.on_command_loss'] = FallbackParams().on_command_loss
    # Used with sync:=true only (synchronous simulated time): which loops the plant waits for.
    plant['sync_loops'] = ['position_controller', 'attitude_controller']
    plant['sync_rates_hz'] = [float(s.outer_rate_hz), float(s.inner_rate_hz)]
    plant.update(_typed(DisturbanceParams, s.disturbance, 'disturbance.'))
    plant.update(_typed(NoiseParams, s.noise, 'noise.'))
    plant.update(_typed(GroundParams, s.ground, 'ground.'))
    outer_cls = outer_registry().get_class(s.outer)
    position: dict[str, Any] = {
        'controller': s.outer,
        'vehicle': s.vehicle,
        'rate_hz': float(s.outer_rate_hz),
        'reference': s.reference,
    }
    position.update(_typed(REFERENCES.get_class(s.reference).Params, s.reference_params, f'{s.reference}.'))
    position.update(_typed(outer_cls.Params, s.outer_params, f'{s.outer}.'))
    inner_cls = inner_registry().get_class(s.inner)
    attitude: dict[str, Any] = {
        'controller': s.inner,
        'vehicle': s.vehicle,
        'rate_hz': float(s.inner_rate_hz),
        'mode': mode,
        'sync_outer_rate_hz': float(s.outer_rate_hz),
    }
    attitude['trigger'] = trigger
    attitude.update(_typed(TRIGGERS.get_class(trigger).Params, trigger_values, f'{trigger}.'))
    attitude.update(_typed(inner_cls.Params, s.inner_params, f'{s.inner}.'))
    return {'plant': plant, 'position_controller': position, 'attitude_controller': attitude}


def share_command_timeout(params: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The attitude loop's parameter that tells it the plant's command timeout, from the plant's
    section of params (its default when unset), so it holds the heartbeat rule live too."""
    return {'plant_command_timeout_s': float(params['plant'].get('command_timeout_s', COMMAND_TIMEOUT_S))}


def check_watchdog(params: dict[str, dict[str, Any]]) -> None:
    """ParameterError (one line) when the attitude loop's heartbeat is not shorter than the
    plant's command timeout (docs/failsafes.md): such a flight would cut its own motors."""
    attitude, plant = params['attitude_controller'], params['plant']
    if attitude.get('mode', 'periodic') == 'periodic':
        heartbeat = 1.0 / float(attitude.get('rate_hz', 100.0))
    else:
        trigger = attitude.get('trigger', 'relative')
        default = TRIGGERS.get_class(trigger).Params().max_silence_s
        heartbeat = float(attitude.get(f'{trigger}.max_silence_s', default))
    problem = heartbeat_problem(heartbeat, float(plant.get('command_timeout_s', COMMAND_TIMEOUT_S)))
    if problem:
        raise ParameterError(problem)


def as_params_file(params: dict[str, dict[str, Any]], namespace: str = '') -> dict:
    """The ROS 2 parameter-file layout ({node: {ros__parameters: {...}}}); under a namespace the
    keys are the fully qualified node names, as ROS matches them."""
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return {(f'{ns}/{node}' if ns else node): {'ros__parameters': values} for node, values in params.items()}


def tuned_parameter_file(s: Scenario, point: Point, namespace: str = '**') -> dict[str, Any]:
    """The attitude node's parameters for scenario s in event mode with point's trigger (every
    parameter of the trigger written out), as a ROS 2 parameter file (YAML dictionary)."""
    values = dataclasses.asdict(make_trigger(point.trigger, point.values).p)
    flown = s.with_changes(trigger=point.trigger, trigger_params=values)
    node = {'attitude_controller': node_parameters(flown, 'event')['attitude_controller']}
    return as_params_file(node, namespace)
