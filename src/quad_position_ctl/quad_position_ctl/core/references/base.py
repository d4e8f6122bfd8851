"""The reference interface: trajectories with analytic first and second derivatives.

Each reference is selected by name (REFERENCES) and configured by its Params dataclass, so the
position node can declare its fields as ROS parameters. One file per reference in this folder;
every file is imported on first use of REFERENCES.
"""

from __future__ import annotations

from quad_core.params import Registry, build
from quad_core.state import RefSample

REFERENCES = Registry(
    'reference',
    plugins='quad_position_ctl.core.references',
    entry_group='quad_cascade.references',
)


class Reference:
    name = ''
    description = ''
    Params: type

    def __init__(self, params: object) -> None:
        self.p = params

    def sample(self, t: float) -> RefSample:
        raise NotImplementedError

    def retune(self, params: object) -> None:
        """New parameters (same schema, validated) from the next sample on."""
        self.p = params


def make_reference(name: str, values: dict | None = None) -> Reference:
    cls = REFERENCES.get_class(name)
    return cls(build(cls.Params, values, prefix=f'{name}.'))
