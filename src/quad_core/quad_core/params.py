"""Parameter schemas: one dataclass per configurable thing, with a description and a range per field.

The ROS nodes turn these into declared parameters with descriptors (and the same ranges); the
headless tools build the same dataclasses from scenario dictionaries. Validation lives here, once.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import math
import pkgutil
from collections.abc import Mapping
from dataclasses import field
from typing import Any, TypeVar

T = TypeVar('T')


class ParameterError(ValueError):
    """An invalid parameter value; its message is one line a user can act on."""


def param(
    default: Any,
    description: str,
    lo: float | None = None,
    hi: float | None = None,
    choices: tuple[str, ...] | None = None,
    any_length: bool = False,
) -> Any:
    """A dataclass field with the metadata a ROS ParameterDescriptor needs.

    lo/hi bound every element of a numeric or list value (inclusive); choices bound a string.
    A list value needs as many elements as its default, unless any_length.
    """
    meta = {'description': description, 'lo': lo, 'hi': hi, 'choices': choices}
    if any_length:
        meta['length'] = None
    if isinstance(default, (list, tuple)):
        return field(default_factory=lambda d=tuple(default): d, metadata=meta)
    return field(default=default, metadata=meta)


def fields_of(cls: type) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(cls) if 'description' in f.metadata]


def check_value(
    name: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    choices: tuple[str, ...] | None = None,
    length: int | None = None,
) -> Any:
    """Raise ParameterError with one line if value breaks its field's rule; return value.

    The one validation of a parameter value: schemas (``validate``), the nodes' declared and
    live-set parameters and the parameter files all come here."""
    if choices is not None:
        if value not in choices:
            raise ParameterError(f'{name}={value!r} is not one of {", ".join(choices)}')
        return value
    if isinstance(value, (bool, str)):
        return value
    values = value if isinstance(value, (list, tuple)) else [value]
    if length is not None and len(values) != length:
        raise ParameterError(f'{name} needs {length} values, got {len(values)}')
    for v in values:
        if isinstance(v, str):  # a list of names: no range applies
            continue
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ParameterError(f'{name}={value!r} must be finite numbers')
        if lo is not None and v < lo:
            raise ParameterError(f'{name}={value!r} is below its minimum {lo:g}')
        if hi is not None and v > hi:
            raise ParameterError(f'{name}={value!r} is above its maximum {hi:g}')
    return value


def field_length(f: dataclasses.Field) -> int | None:
    """How many values a list field needs (its default's length), None for a scalar field."""
    if 'length' in f.metadata:
        return f.metadata['length']
    if f.default_factory is not dataclasses.MISSING:
        return len(f.default_factory())
    return None


def check_field(f: dataclasses.Field, value: Any, name: str) -> Any:
    """check_value with the rule written in the field's metadata (``param``)."""
    meta = f.metadata
    return check_value(name, value, meta['lo'], meta['hi'], meta['choices'], field_length(f))


def validate(obj: Any, prefix: str = '') -> Any:
    """Raise ParameterError naming the first field of obj out of its range; return obj.

    A schema with constraints between fields gives a ``check(prefix)`` method that raises too."""
    for f in fields_of(type(obj)):
        check_field(f, getattr(obj, f.name), prefix + f.name)
    check = getattr(obj, 'check', None)
    if check is not None:
        check(prefix)
    return obj


def build(cls: type[T], values: Mapping[str, Any] | None = None, prefix: str = '') -> T:
    """cls(**values) with unknown keys refused and every value validated."""
    values = dict(values or {})
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ParameterError(f'unknown parameter {prefix}{unknown[0]} (known: {", ".join(sorted(known))})')
    for f in dataclasses.fields(cls):
        if f.name in values and isinstance(values[f.name], list):
            values[f.name] = tuple(values[f.name])
        if (
            f.name in values
            and isinstance(f.default, float)
            and isinstance(values[f.name], int)
            and not isinstance(values[f.name], bool)
        ):
            values[f.name] = float(values[f.name])
    return validate(cls(**values), prefix)


@functools.cache
def announced_entry_points() -> Any:
    """Every installed package's entry points (importlib.metadata.EntryPoints), read once per
    process: each read walks every installed distribution (40-70 ms here), and a node fills two
    registries, ./quad its command list and then the registries of the parts."""
    # importlib.metadata costs 0.1 s to import; code that fills no registry and lists no command
    # never needs it.
    from importlib.metadata import entry_points

    return entry_points()


class Registry(dict):
    """Name -> class, for controllers, triggers, references and vehicles; unknown names fail clearly.

    With plugins (a package name), every module of that package is imported on the first read
    (lookup, iteration, membership), so a new part is registered by writing its file. With
    entry_group, the parts other installed packages announce in that entry-point group
    (docs/architecture.md, "Parts from your own package") are loaded next: an entry point names
    a module that registers its parts, or a part class. A name already registered by another
    class is refused, so no plugin shadows a built-in part."""

    def __init__(self, kind: str, plugins: str | None = None, entry_group: str | None = None) -> None:
        super().__init__()
        self.kind = kind
        self.plugins = plugins
        self.entry_group = entry_group
        self._loaded = plugins is None and entry_group is None

    def load(self) -> Registry:
        if not self._loaded:
            self._loaded = True
            if self.plugins:
                package = importlib.import_module(self.plugins)
                for info in pkgutil.iter_modules(package.__path__):
                    importlib.import_module(f'{self.plugins}.{info.name}')
            if self.entry_group:
                self._load_entry_points()
        return self

    def _load_entry_points(self) -> None:
        for ep in announced_entry_points().select(group=self.entry_group):
            try:
                loaded = ep.load()
            except Exception as e:  # a broken plugin is named in one line, not a traceback
                raise ParameterError(f'{self.kind} plugin {ep.name} ({ep.value}) failed to load: {e}') from e
            if isinstance(loaded, type):
                self.register(loaded)

    def register(self, cls: type) -> type:
        existing = super().get(cls.name)
        if existing is not None and existing is not cls:
            raise ParameterError(
                f'{self.kind} {cls.name!r} of {cls.__module__} would shadow the one of {existing.__module__}'
            )
        self[cls.name] = cls
        return cls

    def get_class(self, name: str) -> type:
        self.load()
        if name not in self:
            raise ParameterError(f'unknown {self.kind} {name!r} (known: {", ".join(sorted(self))})')
        return self[name]

    def __iter__(self):
        return super(Registry, self.load()).__iter__()

    def __contains__(self, name: object) -> bool:
        return super(Registry, self.load()).__contains__(name)

    def __len__(self) -> int:
        return super(Registry, self.load()).__len__()

    def keys(self):
        return super(Registry, self.load()).keys()

    def items(self):
        return super(Registry, self.load()).items()

    def values(self):
        return super(Registry, self.load()).values()
