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

    def retune(self, params: object) -> None:
        """New parameters (same schema, validated) from the next sample on; integrators and
        filter states are kept, so a change of gain does not jump (docs/parameters.md, "Live")."""
        self.p = params
        self.retuned()

    def retuned(self) -> None:
        """Rebuild what reset() derived from self.p (gains, filter constants), keeping state.
        Called by retune(), also before the first reset(); controllers that derive nothing keep
        this no-op."""
