"""Parameter tables generated from the nodes and the core schemas (``./quad describe``).

docs/parameters.md is this output; tests/test_docs.py keeps the two equal."""

from __future__ import annotations

import dataclasses
import shutil
import tempfile
from pathlib import Path
from typing import Any

import rclpy
from rclpy.parameter import Parameter

from quad_attitude_ctl.core.base import inner_registry
from quad_attitude_ctl.core.triggers import TRIGGERS
from quad_bag.store import BagWriter
from quad_cascade.nodes import BAG_NODES, CASCADE, STACK_NODES
from quad_core.params import fields_of
from quad_position_ctl.core.base import outer_registry
from quad_position_ctl.core.references import REFERENCES
from quad_runner.graph import domain_lease

# Shown as defaults in the table instead of what the describe run had to pass to build the node.
SHOWN = {('recorder', 'output'): '', ('player', 'bag'): ''}


def _part_registries() -> tuple[tuple[str, Any], ...]:
    """(title, registry) of every kind of selectable part, whose parameters each node declares
    under ``<part>.`` for the part it selected (tabulated from the schemas, not per node)."""
    return (
        ('Outer controllers (`position_controller`, parameter prefix `<controller>.`, all live)', outer_registry()),
        ('Inner controllers (`attitude_controller`, prefix `<controller>.`, all live)', inner_registry()),
        (
            'Triggers (`attitude_controller`, used in `mode:=event`, prefix `<trigger>.`, all live)',
            {k: v for k, v in TRIGGERS.items() if k != 'periodic'},
        ),
        ('References (`position_controller`, prefix `<reference>.`, all live)', REFERENCES),
    )


def _part_prefixes() -> tuple[str, ...]:
    return tuple(f'{name}.' for _, registry in _part_registries() for name in registry)


def _fmt_value(v: Any) -> str:
    if isinstance(v, (list, tuple)):
        return '[' + ', '.join(_fmt_value(x) for x in v) + ']'
    if isinstance(v, float):
        return f'{v:g}'
    if isinstance(v, str):
        return f'`{v}`' if v else "`''`"
    return str(v).lower() if isinstance(v, bool) else str(v)


def _range(lo: Any, hi: Any, choices: Any) -> str:
    if choices:
        return ', '.join(choices)
    if lo is None and hi is None:
        return ''
    lo_s = '-inf' if lo is None or lo <= -1e299 else f'{lo:g}'
    hi_s = 'inf' if hi is None or hi >= 1e299 else f'{hi:g}'
    return f'[{lo_s}, {hi_s}]'


def node_tables() -> str:
    """Each node's own parameters, read from an instance of it built on a context of its own
    (defaults, descriptors); the bag nodes get a scratch bag to start on."""
    scratch = Path(tempfile.mkdtemp(prefix='quad-describe-'))
    BagWriter(scratch / 'tiny').close()
    overrides = {
        'recorder': [Parameter('output', Parameter.Type.STRING, str(scratch / 'rec'))],
        'player': [Parameter('bag', Parameter.Type.STRING, str(scratch / 'tiny'))],
    }
    out = []
    with domain_lease() as dom:
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=dom)
        try:
            for spec in (*CASCADE, *BAG_NODES, *STACK_NODES):
                node = spec.load()(context=ctx, parameter_overrides=overrides.get(spec.name, []))
                out += _node_table(spec.name, node)
                if spec.name == 'recorder':
                    node.writer.close()
                node.destroy_node()
        finally:
            rclpy.try_shutdown(context=ctx)
            shutil.rmtree(scratch, ignore_errors=True)
    return '\n'.join(out)


def _node_table(node_name: str, node: Any) -> list[str]:
    """The markdown table of one node's own parameters (its parts' prefixed ones have their own)."""
    prefixes = _part_prefixes()
    out = [f'#### `{node_name}`\n', '| parameter | default | range | live | description |', '|---|---|---|---|---|']
    for name in sorted(node._parameters):
        if name.startswith(prefixes) or name in ('use_sim_time', 'start_type_description_service'):
            continue
        d = node.describe_parameter(name)
        value = SHOWN.get((node_name, name), node.get_parameter(name).value)
        rng = ''
        if d.floating_point_range:
            r = d.floating_point_range[0]
            rng = _range(r.from_value, r.to_value, None)
        elif d.integer_range:
            r = d.integer_range[0]
            rng = _range(r.from_value, r.to_value, None)
        elif d.additional_constraints:
            rng = d.additional_constraints.removeprefix('one of: ')
        live = '' if d.read_only else 'yes'
        out.append(f'| `{name}` | {_fmt_value(value)} | {rng} | {live} | {d.description} |')
    out.append('')
    return out


def schema_tables() -> str:
    out = []
    for title, registry in _part_registries():
        out.append(f'#### {title}\n')
        out.append('| name.parameter | default | range | description |')
        out.append('|---|---|---|---|')
        for name in sorted(registry):
            cls = registry[name]
            for f in fields_of(cls.Params):
                default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
                rng = _range(f.metadata['lo'], f.metadata['hi'], f.metadata['choices'])
                out.append(f'| `{name}.{f.name}` | {_fmt_value(default)} | {rng} | {f.metadata["description"]} |')
        out.append('')
    return '\n'.join(out)


def markdown() -> str:
    return node_tables() + '\n' + schema_tables()
