"""Checks the launch file runs before it starts anything (launch is not on PyPI, so they live
here, where the tests can call them)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import yaml

from quad_core.params import ParameterError
from quad_lab.node_params import check_watchdog, share_command_timeout
from quad_node_framework.lifecycle import sync_problem


def check_params_file(path: str, mode: str | None = None) -> None:
    """ParameterError (one line) when the flight in this parameter file would cut its own motors:
    the attitude heartbeat not shorter than the plant's command timeout (docs/failsafes.md).
    Sections are matched by node name under any namespace key (``/**/plant``, ``/uav1/plant``)."""
    params = _watchdog_sections(path)
    if mode:
        params['attitude_controller']['mode'] = mode
    check_watchdog(params)


def check_lifecycle(lifecycle: bool, sync: bool) -> None:
    """ParameterError (one line) for managed nodes on synchronous time, which the nodes refuse at
    configure: refused before anything starts (docs/lifecycle.md)."""
    problem = sync_problem(lifecycle, sync)
    if problem:
        raise ParameterError(problem)


def _watchdog_sections(path: str) -> dict[str, dict[str, Any]]:
    with open(path) as fh:
        data: dict[str, Any] = yaml.safe_load(fh) or {}
    sections = {str(key).rsplit('/', 1)[-1]: (value or {}).get('ros__parameters', {}) for key, value in data.items()}
    return {name: dict(sections.get(name) or {}) for name in ('attitude_controller', 'plant')}


def attitude_overrides(path: str) -> dict[str, Any]:
    """What the launch adds to the attitude loop's parameters: the plant's command timeout from
    the file, so the loop refuses a live heartbeat that would not fit in it."""
    return share_command_timeout(_watchdog_sections(path))


def fleet_overrides(path: str, index: int, spacing_m: float) -> dict[str, dict[str, Any]]:
    """Parameters that put vehicle index (0 for the first) spacing_m x index along x from the
    file's start position, its built-in reference moved with it."""
    if index == 0:
        return {'plant': {}, 'position_controller': {}}
    with open(path) as fh:
        data: dict[str, Any] = yaml.safe_load(fh) or {}
    plant = next((v or {} for k, v in data.items() if str(k).rsplit('/', 1)[-1] == 'plant'), {})
    x, y, z = (plant.get('ros__parameters') or {}).get('initial_position', (0.0, 0.0, 1.0))
    dx = spacing_m * index
    return {
        'plant': {'initial_position': [float(x) + dx, float(y), float(z)]},
        'position_controller': {'reference_offset': [dx, 0.0, 0.0]},
    }


TRANSPORT_VARIABLE = 'FASTDDS_BUILTIN_TRANSPORTS'
TRANSPORTS = ('udp', 'default')


def dds_environment(transport: str, environ: Mapping[str, str]) -> dict[str, str]:
    """What the suite's processes add to their environment for transport ('udp': Fast DDS on
    UDPv4 only; 'default': Fast DDS's own choice, shared memory and UDP). Fast DDS's
    shared-memory transport makes every publisher wait for its port health check when a
    subscriber process dies without closing (SIGKILL): a killed recorder stalled the whole
    cascade for 0.3-2 s and once crashed the vehicle; on UDP a dead reader costs nothing
    (docs/reliability.md, node kill). A FASTDDS_BUILTIN_TRANSPORTS the user set wins."""
    if transport not in TRANSPORTS:
        raise ValueError(f'dds_transport must be one of {", ".join(TRANSPORTS)}, got {transport!r}')
    if transport == 'default' or TRANSPORT_VARIABLE in environ:
        return {}
    return {TRANSPORT_VARIABLE: 'UDPv4'}
