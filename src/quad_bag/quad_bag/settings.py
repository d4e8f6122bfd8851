"""The bag nodes' own settings (docs/parameters.md, `recorder` and `player`): one schema each,
declared field by field in this order. A list of topics defaults to one empty name, the ROS
spelling of an empty string list (an empty list has no type on the command line). Pure, no ROS."""

from __future__ import annotations

from dataclasses import dataclass

from quad_core.params import ParameterError, param

NO_NAMES = ('',)


@dataclass(frozen=True)
class RecorderSettings:
    output: str = param('', 'bag folder to create (default: bag_<date>_<time>)')
    topics: tuple[str, ...] = param(
        NO_NAMES,
        'topics to record (relative names resolve in the node namespace); empty: every topic, as they appear',
        any_length=True,
    )
    types: tuple[str, ...] = param(
        NO_NAMES,
        'optional message types of topics, in the same order (pkg/msg/Type): subscribe before any publisher appears',
        any_length=True,
    )
    exclude: tuple[str, ...] = param(NO_NAMES, 'topics never recorded', any_length=True)
    discovery_period_s: float = param(0.2, 'how often to look for new topics (s)', 0.01, 60.0)
    flush_period_s: float = param(1.0, 'how often chunks are written to disk (s)', 0.01, 3600.0)
    queue_depth: int = param(1000, 'subscription queue depth per topic', 1, 1000000)
    stats_path: str = param('', 'write what was recorded and missed as JSON here on exit')

    def check(self, prefix: str = '') -> None:
        """types, when given, name one type per topic (quad_core.params.validate calls this)."""
        topics, types = [t for t in self.topics if t], [t for t in self.types if t]
        if types and len(types) != len(topics):
            raise ParameterError(f'{prefix}types has {len(types)} entries for {len(topics)} topics')


@dataclass(frozen=True)
class PlayerSettings:
    bag: str = param('', 'bag folder or .mcap file to play')
    rate: float = param(1.0, 'playback speed factor', 1e-3, 1e3)
    start_offset_s: float = param(0.0, 'skip this much of the bag (s)', 0.0, 1e9)
    loop: bool = param(False, 'start again at the end')
    topics: tuple[str, ...] = param(NO_NAMES, 'topics to play; empty: all', any_length=True)
    exclude: tuple[str, ...] = param(NO_NAMES, 'topics not to play', any_length=True)
    clock: bool = param(False, 'publish /clock from bag time')
    clock_rate_hz: float = param(100.0, '/clock publish rate in bag time (Hz)', 1.0, 1e4)
    wait_subscribers: int = param(1, 'matched subscribers each topic needs before playing', 0, 1000)
    wait_timeout_s: float = param(10.0, 'longest wait for subscribers (s)', 0.0, 3600.0)
