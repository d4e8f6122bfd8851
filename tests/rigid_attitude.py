"""The rigid-body plant (torques applied as commanded, no drag) flown by one inner controller
from level flight at yaw 0.2, for the tests of the inner laws on their own."""

from dataclasses import replace

import numpy as np

from quad_core.vehicles import PAPER002
from quad_plant.core.disturbances import DisturbanceParams
from quad_plant.core.dynamics import QuadrotorPlant


def attitude_errors(
    ctl, setpoint: np.ndarray, seconds: float, hold_s: float, disturbance: DisturbanceParams | None = None
) -> np.ndarray:
    """Attitude errors (N, 3) after each hold, the command recomputed and sent every hold_s."""
    rigid = replace(PAPER002, actuator='wrench', drag_angular=(0.0, 0.0, 0.0), drag_linear=(0.0, 0.0, 0.0))
    plant = QuadrotorPlant(rigid, dt=1e-3, disturbance=disturbance)
    plant.reset([0.0, 0.0, 10.0], yaw=0.2)
    ctl.reset(plant.measure(), setpoint)
    errors = []
    for _ in range(int(round(seconds / hold_s))):
        u = ctl.update(plant.measure(), setpoint)
        ctl.applied(u, np.ones(1, bool))
        plant.command(u)
        plant.step(int(round(hold_s / 1e-3)))
        errors.append(plant.true_state().euler[0] - setpoint[0, :3])
    return np.array(errors)
