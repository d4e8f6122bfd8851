"""The plant's motor watchdog, standing in for a vehicle's own (docs/failsafes.md): no command
for ``command_timeout_s`` turns the motors off. An event-triggered loop is silent by design, so
its heartbeat must come well inside that time, or a quiet stretch of a healthy flight would
cut the motors. Shared: the plant applies the timeout, the attitude loop and the launch checks
refuse a heartbeat that would not fit in it."""

from __future__ import annotations

COMMAND_TIMEOUT_S = 1.0  # the Crazyflie's commander cuts the motors after 2 s, levels after 0.5 s


def heartbeat_problem(heartbeat_s: float, timeout_s: float) -> str | None:
    """One line saying why a flight must not start, or None: the longest silence of the attitude
    loop (its heartbeat; 0: none) must be shorter than the plant's command timeout (0: off)."""
    if timeout_s <= 0:
        return None
    if heartbeat_s <= 0:
        return (
            f'the attitude trigger has no heartbeat (max_silence_s = 0) but the plant turns the motors off '
            f'after {timeout_s:g} s without control (command_timeout_s): set a heartbeat shorter than that'
        )
    if heartbeat_s >= timeout_s:
        return (
            f'the attitude heartbeat (max_silence_s = {heartbeat_s:g} s) is not shorter than the plant '
            f'command_timeout_s ({timeout_s:g} s): a quiet stretch would turn the motors off'
        )
    return None
