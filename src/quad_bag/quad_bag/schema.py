"""Message definitions and type hashes the way rosbag2 stores them, from the installed .msg files."""

from __future__ import annotations

import functools
import importlib
import json
import os
import re

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

PRIMITIVES = {
    'bool',
    'byte',
    'char',
    'float32',
    'float64',
    'int8',
    'uint8',
    'int16',
    'uint16',
    'int32',
    'uint32',
    'int64',
    'uint64',
    'string',
    'wstring',
    'time',
    'duration',
}
SEPARATOR = '=' * 80


class SchemaError(ValueError):
    pass


def split_type(type_name: str) -> tuple[str, str]:
    """'geometry_msgs/msg/Wrench' or 'geometry_msgs/Wrench' -> ('geometry_msgs', 'Wrench')."""
    parts = type_name.split('/')
    if len(parts) == 3 and parts[1] == 'msg':
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise SchemaError(f'not a message type name: {type_name!r}')


def _share(pkg: str) -> str:
    try:
        return get_package_share_directory(pkg)
    except PackageNotFoundError:
        raise SchemaError(f'message package {pkg} is not installed') from None


@functools.cache
def msg_text(pkg: str, name: str) -> str:
    path = os.path.join(_share(pkg), 'msg', f'{name}.msg')
    try:
        with open(path, encoding='utf-8') as fh:
            return fh.read()
    except OSError:
        raise SchemaError(f'no definition for {pkg}/msg/{name} ({path})') from None


def field_types(pkg: str, text: str) -> list[str]:
    """The non-primitive field types of a .msg text, as 'pkg/Type'."""
    out = []
    for raw in text.splitlines():
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        tokens = line.split()
        if len(tokens) < 2 or '=' in tokens[1] or (len(tokens) > 2 and tokens[2].startswith('=')):
            continue  # a constant
        base = re.sub(r'\[.*\]$', '', tokens[0])
        base = re.sub(r'<=\d+$', '', base)
        if base in PRIMITIVES:
            continue
        out.append(base if '/' in base else f'{pkg}/{base}')
    return out


@functools.cache
def definition(type_name: str) -> str:
    """The type's own .msg text, then each dependency once, depth-first in sorted order."""
    pkg, name = split_type(type_name)
    parts = [msg_text(pkg, name)]
    seen = {f'{pkg}/{name}'}

    def visit(dep_pkg: str, text: str) -> None:
        for dep in sorted(set(field_types(dep_pkg, text))):
            if dep in seen:
                continue
            seen.add(dep)
            d_pkg, d_name = split_type(dep)
            d_text = msg_text(d_pkg, d_name)
            parts.append(f'\n{SEPARATOR}\nMSG: {dep}\n{d_text}')
            visit(d_pkg, d_text)

    visit(pkg, parts[0])
    return ''.join(parts)


@functools.cache
def type_hash(type_name: str) -> str:
    """RIHS01 hash from share/<pkg>/msg/<Type>.json; '' when it is not installed."""
    pkg, name = split_type(type_name)
    try:
        with open(os.path.join(_share(pkg), 'msg', f'{name}.json'), encoding='utf-8') as fh:
            data = json.load(fh)
        return data['type_hashes'][0]['hash_string']
    except (OSError, KeyError, IndexError, ValueError, SchemaError):
        return ''


def message_class(type_name: str):
    """The Python class of 'pkg/msg/Type' (imports the ROS message package)."""
    pkg, name = split_type(type_name)
    try:
        return getattr(importlib.import_module(f'{pkg}.msg'), name)
    except (ImportError, AttributeError):
        raise SchemaError(f'message type {type_name} is not installed') from None
