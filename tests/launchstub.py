"""Run a launch file without ROS 2's launch (not on PyPI): stand-ins of the few launch and
launch_ros classes our launch files use record what they are given, and expand() walks the
description as ``ros2 launch`` would (arguments, their defaults and choices, opaque functions,
included files) to the nodes it would start, each with its package, executable, name,
namespace, parameters and environment. start() starts them as launch_ros would."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import types
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml


class LaunchConfiguration:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: Any) -> str:
        return context.launch_configurations[self.name]


class PythonExpression:
    def __init__(self, parts: list[Any]) -> None:
        self.parts = parts

    def perform(self, context: Any) -> str:
        return str(eval(''.join(_perform(p, context) for p in self.parts)))  # what launch does with it


class DeclareLaunchArgument:
    def __init__(self, name: str, default_value: Any = None, choices: list[str] | None = None, **_: Any) -> None:
        self.name, self.default_value, self.choices = name, default_value, choices


class OpaqueFunction:
    def __init__(self, function: Any) -> None:
        self.function = function


class PythonLaunchDescriptionSource:
    def __init__(self, path: str) -> None:
        self.path = path


class IncludeLaunchDescription:
    def __init__(self, source: PythonLaunchDescriptionSource, launch_arguments: Any = ()) -> None:
        self.source, self.arguments = source, list(launch_arguments)


class LaunchDescription:
    def __init__(self, entities: list[Any]) -> None:
        self.entities = entities


class Node:
    def __init__(self, **kwargs: Any) -> None:
        self.kwargs = kwargs


@dataclass
class Started:
    """One node the launch would start."""

    package: str
    executable: str
    name: str
    namespace: str
    parameters: list[Any]  # parameter file paths and dicts, in order
    env: dict[str, str] = field(default_factory=dict)


def _perform(value: Any, context: Any) -> Any:
    return value.perform(context) if hasattr(value, 'perform') else value


def _stub_modules() -> dict[str, types.ModuleType]:
    def module(name: str, **members: Any) -> types.ModuleType:
        m = types.ModuleType(name)
        m.__dict__.update(members)
        return m

    return {
        'launch': module('launch', LaunchDescription=LaunchDescription),
        'launch.actions': module(
            'launch.actions',
            DeclareLaunchArgument=DeclareLaunchArgument,
            OpaqueFunction=OpaqueFunction,
            IncludeLaunchDescription=IncludeLaunchDescription,
        ),
        'launch.substitutions': module(
            'launch.substitutions', LaunchConfiguration=LaunchConfiguration, PythonExpression=PythonExpression
        ),
        'launch.launch_description_sources': module(
            'launch.launch_description_sources', PythonLaunchDescriptionSource=PythonLaunchDescriptionSource
        ),
        'launch_ros': module('launch_ros'),
        'launch_ros.actions': module('launch_ros.actions', Node=Node),
    }


def _description(path: Path) -> LaunchDescription:
    saved = {k: sys.modules.get(k) for k in _stub_modules()}
    sys.modules.update(_stub_modules())
    try:
        spec = importlib.util.spec_from_file_location(f'launchfile_{path.stem.replace(".", "_")}', path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod.generate_launch_description()
    finally:
        for k, v in saved.items():
            if v is None:
                sys.modules.pop(k, None)
            else:
                sys.modules[k] = v


def expand(path: str | Path, arguments: dict[str, str] | None = None) -> list[Started]:
    """The nodes `ros2 launch <path> k:=v ...` would start (ValueError for a value off its choices)."""
    context = types.SimpleNamespace(launch_configurations=dict(arguments or {}))
    started: list[Started] = []
    _walk(_description(Path(path)).entities, context, started)
    return started


def _walk(entities: list[Any], context: Any, started: list[Started]) -> None:
    for e in entities:
        if isinstance(e, DeclareLaunchArgument):
            configs = context.launch_configurations
            if e.name not in configs:
                configs[e.name] = _perform(e.default_value, context)
            if e.choices and configs[e.name] not in e.choices:
                raise ValueError(f'{e.name}:={configs[e.name]} is none of {e.choices}')
        elif isinstance(e, OpaqueFunction):
            _walk(e.function(context) or [], context, started)
        elif isinstance(e, IncludeLaunchDescription):
            args = {k: str(_perform(v, context)) for k, v in e.arguments}
            started += expand(e.source.path, args)
        elif isinstance(e, Node):
            kw = {k: _perform(v, context) for k, v in e.kwargs.items()}
            started.append(
                Started(
                    kw['package'],
                    kw['executable'],
                    kw['name'],
                    str(kw.get('namespace') or ''),
                    list(kw.get('parameters') or []),
                    dict(kw.get('additional_env') or {}),
                )
            )


def start(node: Started, env: dict[str, str], workdir: Path, executable: Any) -> subprocess.Popen:
    """Start node as launch_ros does: its name and namespace remapped, its parameter files and
    dicts (later ones win) as parameter files; output to workdir/<name>.log."""
    argv = [executable(node.package, node.executable), '--ros-args', '-r', f'__node:={node.name}']
    if node.namespace:
        argv += ['-r', f'__ns:=/{node.namespace.strip("/")}']
    for k, p in enumerate(node.parameters):
        if isinstance(p, dict):
            f = workdir / f'{node.name}_params_{k}.yaml'
            f.write_text(yaml.safe_dump({'/**': {'ros__parameters': p}}))
            p = f
        argv += ['--params-file', str(p)]
    log = open(workdir / f'{node.name}.log', 'w')  # noqa: SIM115 -- held by the process
    return subprocess.Popen(argv, env={**env, **node.env}, stdout=log, stderr=subprocess.STDOUT)
