"""The attitude node's own settings (docs/parameters.md, `attitude_controller`): one schema,
declared field by field in this order; the selected controller's and trigger's schemas and the
envelope's follow under their prefixes. Pure, no ROS."""

from __future__ import annotations

from dataclasses import dataclass

from quad_core.params import param
from quad_core.vehicles import VEHICLES
from quad_core.watchdog import COMMAND_TIMEOUT_S

MODES = ('periodic', 'event')


@dataclass(frozen=True)
class AttitudeSettings:
    """controller and trigger choose among the registered parts (their choices come at run time)."""

    controller: str = param('rct002', 'inner-loop controller')
    vehicle: str = param('paper002', 'nominal vehicle the controller assumes', choices=tuple(sorted(VEHICLES)))
    rate_hz: float = param(100.0, 'sampling rate of the attitude loop (Hz)', 0.1, 10000.0)
    plant_command_timeout_s: float = param(
        COMMAND_TIMEOUT_S,
        "the plant's command_timeout_s: in event mode the trigger's heartbeat (max_silence_s) must "
        'stay shorter, at start and when set live (s; 0: the plant never cuts the motors)',
        0.0,
        3600.0,
    )
    trigger: str = param('relative', 'event rule used in mode event')
    mode: str = param(
        'periodic',
        'periodic: send every sample; event: send on trigger (live: switches at the next sample)',
        choices=MODES,
    )
    command_stamp: str = param(
        'sample',
        'header stamp of control: sample = when the loop sampled and '
        'sent it; odom = stamp of the odometry it was computed from (end-to-end latency at the plant)',
        choices=('sample', 'odom'),
    )
    stats_path: str = param('', 'write the transmission counters as JSON here on exit')
    rotor_output: bool = param(
        False,
        'also publish each command as per-rotor thrusts on rotor_thrusts (JointState efforts, N), '
        "through the vehicle's mixer, for simulators that take rotor commands",
    )
    sync_outer_rate_hz: float = param(
        0.0, 'with sync: rate of the outer loop whose setpoint an instant waits for (0: none)', 0.0, 10000.0
    )
