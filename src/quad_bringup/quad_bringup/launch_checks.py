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
