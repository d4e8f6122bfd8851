"""QoS profiles as rosbag2 writes them in offered_qos_profiles (a YAML list of dicts)."""

from __future__ import annotations

from typing import Any

import yaml

INFINITE = {'sec': 9223372036, 'nsec': 854775807}


def _duration(d: Any) -> dict:
    if d is None:
        return dict(INFINITE)
    ns = d.nanoseconds if hasattr(d, 'nanoseconds') else int(d)
    if ns <= 0 or ns >= 9223372036854775807:
        return dict(INFINITE)
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def _enum(value: Any) -> str:
    name = getattr(value, 'name', str(value)).lower()
    return {'system_default': 'system_default'}.get(name, name)


def profile_dict(qos: Any) -> dict:
    """An rclpy QoSProfile as one entry of offered_qos_profiles."""
    return {
        'history': _enum(qos.history),
        'depth': int(qos.depth),
        'reliability': _enum(qos.reliability),
        'durability': _enum(qos.durability),
        'deadline': _duration(qos.deadline),
        'lifespan': _duration(qos.lifespan),
        'liveliness': _enum(qos.liveliness),
        'liveliness_lease_duration': _duration(qos.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(qos.avoid_ros_namespace_conventions),
    }


def profiles_yaml(profiles: list[dict]) -> str:
    return yaml.safe_dump(profiles, sort_keys=False, default_flow_style=False)


def parse_profiles(text: str) -> list[dict]:
    if not text:
        return []
    data = yaml.safe_load(text)
    return data if isinstance(data, list) else []
