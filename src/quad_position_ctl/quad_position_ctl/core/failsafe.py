"""The position loop's failsafes as one pure state machine (docs/failsafes.md, "Position loop").

    odometry older than odom_timeout_s        -> odom_lost: no setpoints (the attitude loop's
                                                 own failsafe then flies), until it is fresh
    odometry fresh again                      -> the controller is re-initialised
    planner reference older than reference_timeout_s -> reference_held: hold its last position
    a landing whose reference arrived, the vehicle resting on the ground -> landed: idle
    on the ground before any planner spoke    -> landed: idle until ~/takeoff or a goal
    a take-off, goal or path while landed     -> flying, the controller re-initialised

A take-off, landing or hold is refused, with the reason, when there is no odometry or the plant
says the vehicle crashed or has its motors off (``service_refusal``). Time is in seconds of the
node clock; a timeout of 0 never fires. No ROS: the node feeds the
ages and flags in and logs the transitions this returns.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from quad_core.state import Measurement, resting_on_ground

LANDED_HEIGHT_M = 0.05  # at or below, and slower than LANDED_SPEED_M_S: on the ground
LANDED_SPEED_M_S = 0.2
ODOM_LOST, ODOM_BACK = 'odom_lost', 'odom_back'
REFERENCE_HELD, REFERENCE_BACK = 'reference_held', 'reference_back'
LANDED, IDLE_ON_GROUND, FLYING = 'landed', 'idle_on_ground', 'flying'


def on_the_ground(meas: Measurement) -> bool:
    """The vehicle rests on the ground (height and speed below the landed bounds)."""
    return resting_on_ground(meas, LANDED_HEIGHT_M, LANDED_SPEED_M_S)


# The plant's states (quad_msgs_util.interfaces.VEHICLE_STATES) in which no command reaches
# the vehicle: a take-off, landing or hold asked then cannot be flown.
CANNOT_FLY = {
    'crashed': 'the vehicle crashed: it is no longer flown (restart the plant)',
    'motors_off': 'the motors are off: no control reaches the vehicle (is the attitude loop running?)',
}


def service_refusal(vehicle_state: str | None, have_odometry: bool) -> str | None:
    """Why ~/takeoff, ~/land or ~/hold cannot be done now (one line), or None when it can."""
    if not have_odometry:
        return 'no odometry yet'
    return CANNOT_FLY.get(vehicle_state or '')


def stale(age_s: float, timeout_s: float) -> bool:
    """An input age_s old is stale under timeout_s (0: never stale)."""
    return bool(timeout_s) and age_s > timeout_s


@dataclass
class PositionFailsafe:
    """What the position loop may fly: odometry lost, reference held, landing and landed.

    ``counts`` keeps how often odom_lost and reference_held engaged (the node's /diagnostics);
    ``needs_reset`` is raised when the controller must start afresh on its next sample."""

    odom_lost: bool = False
    reference_held: bool = False
    landing: bool = False
    landed: bool = False
    needs_reset: bool = True
    counts: dict[str, int] = field(default_factory=lambda: {ODOM_LOST: 0, REFERENCE_HELD: 0})

    def watch_odometry(self, age_s: float, timeout_s: float) -> str | None:
        """Feed the odometry's age; returns ODOM_LOST or ODOM_BACK when the state changes."""
        lost = stale(age_s, timeout_s)
        if lost == self.odom_lost:
            return None
        self.odom_lost = lost
        if lost:
            self.counts[ODOM_LOST] += 1
            return ODOM_LOST
        self.needs_reset = True
        return ODOM_BACK

    def watch_reference(self, age_s: float, timeout_s: float) -> str | None:
        """Feed the planner reference's age; returns REFERENCE_HELD or REFERENCE_BACK on a change."""
        held = stale(age_s, timeout_s)
        if held == self.reference_held:
            return None
        self.reference_held = held
        if held:
            self.counts[REFERENCE_HELD] += 1
            return REFERENCE_HELD
        return REFERENCE_BACK

    def fly(self, landing: bool = False) -> None:
        """A take-off, goal, path or hold (landing=False) or a landing (True) starts."""
        if self.landed and not landing:
            self.landed, self.needs_reset = False, True
        self.landing = landing

    def follow_topic(self) -> None:
        """The planner's reference topic takes over from a goal: no landing any more."""
        self.landing = False

    def idle_before_planner(self, on_ground: bool) -> str | None:
        """The first sample with no planner yet: a vehicle on the ground idles (IDLE_ON_GROUND)."""
        if on_ground:
            self.landed = True
            return IDLE_ON_GROUND
        return None

    @property
    def awaiting_touchdown(self) -> bool:
        """A landing flies and has not ended: only then is it worth asking whether it arrived."""
        return self.landing and not self.landed

    def check_landed(self, arrived: bool, on_ground: bool) -> str | None:
        """A landing ends (LANDED) once its reference arrived and the vehicle rests on the ground."""
        if self.awaiting_touchdown and arrived and on_ground:
            self.landed = True
            return LANDED
        return None

    def controller_reset(self) -> bool:
        """True once after a reason to re-initialise the controller (start, odometry back, a
        clock jump, a take-off from the ground); the caller then resets it."""
        reset, self.needs_reset = self.needs_reset, False
        return reset
