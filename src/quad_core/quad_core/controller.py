"""What every loop controller shares, outer or inner: a name, a Params schema, a fixed period."""

from __future__ import annotations

from typing import Any, ClassVar


class SampledController:
    """Base of OuterController and InnerController.

    period: the loop's sample time (s), fixed; vehicle: the *nominal* vehicle the controller
    believes in; batch: number of vehicles controlled in lockstep (rows of every array)."""

    name: ClassVar[str] = ''
    description: ClassVar[str] = ''
    Params: ClassVar[type]

    def __init__(self, vehicle: Any, params: object, period: float, batch: int = 1) -> None:
        if not period > 0:
            raise ValueError(f'controller period must be positive, got {period}')
        self.vehicle = vehicle
        self.p = params
        self.period = period
        self.batch = batch
