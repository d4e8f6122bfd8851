"""Checks the launch file runs before it starts anything (launch is not on PyPI, so they live
here, where the tests can call them)."""

from __future__ import annotations

from typing import Any

import yaml

from .node_params import check_watchdog


def check_params_file(path: str, mode: str | None = None) -> None:
    """ParameterError (one line) when the flight in this parameter file would cut its own motors:
    the attitude heartbeat not shorter than the plant's command timeout (docs/failsafes.md).
    Sections are matched by node name under any namespace key (``/**/plant``, ``/uav1/plant``)."""
    with open(path) as fh:
        data: dict[str, Any] = yaml.safe_load(fh) or {}
    sections = {str(key).rsplit('/', 1)[-1]: (value or {}).get('ros__parameters', {}) for key, value in data.items()}
    params = {name: dict(sections.get(name) or {}) for name in ('attitude_controller', 'plant')}
    if mode:
        params['attitude_controller']['mode'] = mode
    check_watchdog(params)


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
