"""A long flight of the demo cascade with the recorder, watching every process's memory and
every message (docs/reliability.md, soak): the resident set size of each node sampled every few
seconds, its growth after the first minute, and the bag's counts against the senders' own
counters."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from quad_bag.store import read_bag
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import FlightView, fly, recorder_missed

WARM_UP_S = 60.0  # growth is judged after this: imports, caches and DDS pools have settled
RSS_GROWTH_LIMIT_B = 5 * 1024 * 1024


def resident_bytes(pid: int) -> int | None:
    """VmRSS of a process (Linux /proc), None if it is gone."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


@dataclass
class Soak:
    mode: str
    duration_s: float
    rss: dict[str, list[tuple[float, int]]] = field(default_factory=dict)  # name -> (flight time, bytes)
    counts: dict[str, dict[str, int]] = field(default_factory=dict)  # topic -> {'bag', 'sent', 'missed'}
    odom_idle: int | None = None
    exit_codes: dict[str, int] = field(default_factory=dict)
    report: dict[str, Any] = field(default_factory=dict)

    def growth_after_warm_up(self) -> dict[str, int]:
        """Per process: largest RSS after WARM_UP_S minus RSS at WARM_UP_S (bytes)."""
        out = {}
        for name, samples in self.rss.items():
            later = [b for t, b in samples if t >= WARM_UP_S]
            if later:
                out[name] = max(later) - later[0]
        return out

    def summary(self) -> dict[str, Any]:
        return {
            'mode': self.mode,
            'duration_s': self.duration_s,
            'rss_first_mb': {n: s[0][1] / 2**20 for n, s in self.rss.items() if s},
            'rss_last_mb': {n: s[-1][1] / 2**20 for n, s in self.rss.items() if s},
            'rss_growth_after_warm_up_kb': {n: g / 1024 for n, g in self.growth_after_warm_up().items()},
            'counts': self.counts,
            'odom_published_idle': self.odom_idle,
            'exit_codes': self.exit_codes,
            'tracking_rms_m': (self.report.get('tracking') or {}).get('rms_m'),
        }


def _sampler(soak: Soak) -> Any:
    def sample(view: FlightView) -> None:
        # The flight time of each sample is filled in afterwards, from Flight.actions.
        for p in view.launch.procs:
            b = resident_bytes(p.popen.pid)
            if b is not None:
                soak.rss.setdefault(p.name, []).append((0.0, b))

    return sample


def fly_soak(mode: str, duration_s: float, workdir: Path, sample_every_s: float = 5.0) -> Soak:
    """Fly the demo scenario for duration_s (wall time) with the recorder, sampling RSS."""
    soak = Soak(mode, duration_s)
    scenario = get_scenario('demo')
    times = np.arange(0.0, duration_s, sample_every_s)
    flight = fly(
        scenario,
        mode,
        duration_s,
        workdir=workdir / 'run',
        record=workdir / 'bag',
        actions=[(float(t), _sampler(soak)) for t in times],
    )
    when = [t for t, _ in flight.actions]
    for name, samples in soak.rss.items():
        soak.rss[name] = [(when[k], b) for k, (_, b) in enumerate(samples)]
    soak.exit_codes = flight.exit_codes
    soak.report = flight.report
    _count(soak, flight.node_stats, workdir / 'bag')
    return soak


def _count(soak: Soak, stats: dict[str, Any], bag_dir: Path) -> None:
    """The bag's counts against the senders' counters and what the recorder knows it missed
    (from the senders' sequence numbers); the plant's odometry count before the first command."""
    bag = read_bag(bag_dir, allow_incomplete=False)
    att = stats.get('attitude_controller') or {}
    sent = {
        # The loop's own sends and the failsafe's fixed commands (level thrust, idle) both go out on control.
        '/control': (att.get('sent') or 0) + (att.get('failsafe_sent') or 0),
        '/attitude_setpoint': (stats.get('position_controller') or {}).get('published'),
        '/odom': (stats.get('plant') or {}).get('odom_published'),
    }
    missed = {t: recorder_missed(stats, t) for t in sent}
    soak.counts = {
        t: {'bag': bag.topics[t].count if t in bag.topics else 0, 'sent': n, 'missed': missed[t]}
        for t, n in sent.items()
    }
    soak.odom_idle = (stats.get('plant') or {}).get('odom_published_idle')
