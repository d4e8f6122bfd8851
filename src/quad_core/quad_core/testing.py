"""Measurements to drive a controller or trigger without a plant: for the contract tests of
every registered part, and for anyone writing a new one (docs/architecture.md)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from .params import ParameterError, build, fields_of
from .rotations import euler_to_quat
from .state import Measurement


def hover_measurement(batch: int, z: float = 1.0) -> Measurement:
    """batch vehicles at rest, level, yaw 0, at (0, 0, z)."""
    pos = np.tile([0.0, 0.0, z], (batch, 1))
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (batch, 1))
    zero = np.zeros((batch, 3))
    return Measurement(0.0, pos, zero.copy(), quat, zero.copy())


def perturbed_measurement(batch: int, seed: int = 0) -> Measurement:
    """batch vehicles near (0, 0, 1) with random tilts up to 0.2 rad, velocities and rates."""
    rng = np.random.default_rng(seed)
    euler = rng.uniform(-0.2, 0.2, (batch, 3))
    return Measurement(
        0.0,
        rng.normal(0, 0.5, (batch, 3)) + [0, 0, 1],
        rng.normal(0, 0.3, (batch, 3)),
        euler_to_quat(euler),
        rng.normal(0, 0.5, (batch, 3)),
    )


def schema_problems(name: str, part: type) -> list[str]:
    """What is wrong with a registered part's schema, as lines (empty: nothing): a part needs a
    description, every Params field a description (param()), defaults that validate, and every
    field bounded below by 0 must refuse -1 with an error that names it."""
    problems = [] if part.description else [f'{name} has no description']
    described = fields_of(part.Params)
    if len(described) != len(dataclasses.fields(part.Params)):
        problems.append(f'{name}: a Params field has no description')
    try:
        build(part.Params, {})
    except ParameterError as e:
        problems.append(f'{name}: defaults do not validate ({e})')
    for f in described:
        lo = f.metadata['lo']
        if lo is None or lo < 0 or isinstance(f.default, bool):
            continue
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        bad = tuple(-1.0 for _ in default) if isinstance(default, tuple) else -1.0
        try:
            build(part.Params, {f.name: bad}, prefix=f'{name}.')
            problems.append(f'{name}.{f.name} accepts {bad}')
        except ParameterError as e:
            if f.name not in str(e):
                problems.append(f'{name}.{f.name}: the error does not name the field ({e})')
    return problems


def field_variants(params: object) -> list[tuple[str, object]]:
    """For each field of a Params instance, (name, params with that field changed within its
    range): numbers x1.5 (or +0.1 from 0), booleans flipped, a string's next choice."""
    variants = []
    for f in fields_of(type(params)):
        value, lo, hi = getattr(params, f.name), f.metadata['lo'], f.metadata['hi']
        choices = f.metadata['choices']
        if isinstance(value, bool):
            new = not value
        elif isinstance(value, str):
            if not choices or len(choices) < 2:
                continue
            new = choices[(choices.index(value) + 1) % len(choices)]
        elif isinstance(value, tuple):
            new = tuple(_nudged(float(v), lo, hi) for v in value)
        else:
            new = _nudged(value, lo, hi)
        if new != value:
            variants.append((f.name, dataclasses.replace(params, **{f.name: new})))
    return variants


def _nudged(value: float, lo: float | None, hi: float | None) -> float:
    new = value * 1.5 if value else 0.1
    if hi is not None and new > hi:
        new = value - 0.5 * (value - (lo if lo is not None else 0.0))
    return type(value)(new) if isinstance(value, int) else new


def retune_problems(make: Callable[[object], Any], params: object, run: Callable[[Any, int], list]) -> list[str]:
    """What is wrong with a part's retune(), as lines: a field that changes a fresh part's output
    but not a running one's (a live parameter the part silently ignores), or a retune to the
    same values that changes the output. make(params) builds and resets a part; run(part, n)
    steps it n times and returns the outputs."""
    problems = []
    before = 10
    same, plain = make(params), make(params)
    run(same, before)
    run(plain, before)
    same.retune(params)
    if not all(np.array_equal(a, b) for a, b in zip(run(same, 20), run(plain, 20))):
        problems.append('retune() to the same values changes the output')
    for name, changed in field_variants(params):
        reference = make(params)
        run(reference, before)
        baseline = run(reference, 20)
        fresh = make(changed)
        run(fresh, before)
        if all(np.array_equal(a, b) for a, b in zip(run(fresh, 20), baseline)):
            continue  # the field does not act on these inputs
        part = make(params)
        run(part, before)
        part.retune(changed)
        if all(np.array_equal(a, b) for a, b in zip(run(part, 20), baseline)):
            problems.append(f'{name}: changed by retune() but the running part ignores it')
    return problems
