"""The position node's own settings (docs/parameters.md, `position_controller`): one schema,
declared field by field in this order; the selected controller's and reference's schemas follow
under their prefixes. Pure, no ROS."""

from __future__ import annotations

from dataclasses import dataclass

from quad_core.params import param
from quad_core.vehicles import VEHICLES

FOLLOW_TOPIC = 'topic'  # the reference setting's value that follows the reference topic


@dataclass(frozen=True)
class PositionSettings:
    """controller and reference choose among the registered parts (their choices come at run time)."""

    controller: str = param('rct002', 'outer-loop controller')
    vehicle: str = param('paper002', 'nominal vehicle the controller assumes', choices=tuple(sorted(VEHICLES)))
    rate_hz: float = param(50.0, 'control rate (Hz)', 0.1, 10000.0)
    reference: str = param('hover', f'built-in reference, or {FOLLOW_TOPIC!r} to follow the reference topic')
    stats_path: str = param('', 'write the loop counters and timing as JSON here on exit')
    odom_timeout_s: float = param(
        0.25, 'no odometry for this long: stop publishing setpoints until it is back (s; 0: never)', 0.0, 3600.0
    )
    reference_timeout_s: float = param(
        1.0, 'with reference:=topic: no reference for this long: hold its last position (s; 0: never)', 0.0, 3600.0
    )
    reference_offset: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0), 'added to the built-in reference position (m, world ENU): several vehicles fly it apart'
    )
