"""What the commands of ``quad`` share: scenario options, number formatting, KEY=VALUE lists."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from quad_attitude_ctl.core.settings import MODES
from quad_core.params import ParameterError
from quad_lab.core.scenarios import DEFAULT_SCENARIO, SCENARIOS, Scenario, get_scenario

Command = Callable[[argparse.Namespace], int]


def positive_float(text: str) -> float:
    """argparse type: a finite number above zero (durations, rates, real-time factors)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f'must be a finite number above 0, got {text}')
    return value


def positive_int(text: str) -> int:
    """argparse type: a whole number above zero (counts of runs, workers)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a whole number') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'must be at least 1, got {text}')
    return value


class PartNames:
    """The names a part registry holds, looked up on first use. argparse reads an option's
    choices only when the option is given or its command's help printed, so ``./quad --help``
    and the other commands load no controller or trigger module (their compiled kernels are
    most of a second; docs/results.md, "Start-up")."""

    def __init__(self, load: Callable[[], Iterable[str]]) -> None:
        self._load = load
        self._names: list[str] | None = None

    def _all(self) -> list[str]:
        if self._names is None:
            self._names = sorted(self._load())
        return self._names

    def __contains__(self, name: object) -> bool:
        return name in self._all()

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


def _outer_names() -> Iterable[str]:
    from quad_position_ctl.core.base import outer_registry  # on first use: see PartNames

    return outer_registry()


def _inner_names() -> Iterable[str]:
    from quad_attitude_ctl.core.base import inner_registry  # on first use: see PartNames

    return inner_registry()


def _trigger_names() -> Iterable[str]:
    from quad_attitude_ctl.core.triggers import TRIGGERS  # on first use: see PartNames

    return TRIGGERS


OUTER_NAMES, INNER_NAMES, TRIGGER_NAMES = PartNames(_outer_names), PartNames(_inner_names), PartNames(_trigger_names)


def scenario_help() -> str:
    width = max(len(n) for n in SCENARIOS) + 1
    return 'scenarios:\n' + '\n'.join(f'  {n:<{width}} {s.description}' for n, s in SCENARIOS.items())


def add_command(
    sub: Any, name: str, help_: str, func: Command, description: str, scenarios_epilog: bool = True
) -> argparse.ArgumentParser:
    """A subcommand whose --help ends with the list of scenarios."""
    p = sub.add_parser(
        name,
        help=help_,
        description=description,
        epilog=scenario_help() if scenarios_epilog else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.set_defaults(func=func)
    return p


def add_scenario_options(p: argparse.ArgumentParser, mode: bool = True) -> None:
    """--scenario, --mode, --duration, --outer/--inner/--seed overrides and --json."""
    p.add_argument(
        '--scenario',
        default=DEFAULT_SCENARIO,
        choices=list(SCENARIOS),
        metavar='NAME',
        help=f'scenario to run (default: {DEFAULT_SCENARIO}); see below',
    )
    if mode:
        p.add_argument(
            '--mode',
            default='periodic',
            choices=MODES,
            help='attitude-loop transmissions: every sample, or on events (default: periodic)',
        )
    p.add_argument(
        '--duration', type=positive_float, default=None, metavar='S', help="seconds to fly (default: the scenario's)"
    )
    p.add_argument('--outer', choices=OUTER_NAMES, metavar='NAME', help='override the outer controller: %(choices)s')
    p.add_argument('--inner', choices=INNER_NAMES, metavar='NAME', help='override the inner controller: %(choices)s')
    p.add_argument('--seed', type=int, help='override the scenario seed')
    add_trigger_file_option(p)
    p.add_argument('--json', action='store_true', help='print one JSON object (keys in docs/cli.md)')


def add_backend_options(p: argparse.ArgumentParser, chunks: bool = True) -> None:
    """--workers, --backend, --scheduler (and --chunk-runs): where the headless runs fly
    (docs/scaling.md)."""
    p.add_argument('--workers', type=positive_int, default=None, help='local worker processes (default: one per core)')
    p.add_argument(
        '--backend',
        choices=('dask', 'processes'),
        default='dask',
        help='dask: a Dask cluster (an embedded local one unless --scheduler or DASK_SCHEDULER_ADDRESS names '
        'one); processes: worker processes forked from this one (default dask)',
    )
    p.add_argument(
        '--scheduler',
        metavar='tcp://HOST:PORT',
        default=None,
        help='an existing Dask scheduler to run on (default: $DASK_SCHEDULER_ADDRESS, else a local cluster)',
    )
    if chunks:
        p.add_argument(
            '--chunk-runs',
            type=positive_int,
            default=None,
            metavar='N',
            help='runs flown together in one vectorised batch (default 500); results do not depend on it',
        )


def add_trigger_file_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        '--trigger-file',
        metavar='FILE.yaml',
        help="event mode's trigger and thresholds from the attitude node's section of a parameter file "
        '(e.g. what ./quad tune-trigger wrote)',
    )


def with_trigger_file(s: Scenario, path: str | None) -> Scenario:
    """s flying the trigger of the parameter file at path in event mode (s itself when None)."""
    if not path:
        return s
    trigger, values = trigger_from_file(path)
    return s.with_changes(trigger=trigger, trigger_params=values)


def scenario_from(args: argparse.Namespace) -> Scenario:
    """The named scenario with the command line's controller and seed overrides."""
    s = get_scenario(args.scenario)
    changes: dict[str, Any] = {}
    if getattr(args, 'outer', None):
        changes['outer'] = args.outer
        changes['outer_params'] = {}
    if getattr(args, 'inner', None):
        changes['inner'] = args.inner
        changes['inner_params'] = {}
    if getattr(args, 'seed', None) is not None:
        changes['seed'] = args.seed
    return with_trigger_file(s.with_changes(**changes), getattr(args, 'trigger_file', None))


def trigger_from_file(path: str) -> tuple[str, dict[str, Any]]:
    """(trigger, {parameter: value}) from the attitude_controller section of a ROS 2 parameter
    file; ParameterError with the reason when the file has none or names no trigger."""
    import yaml

    from quad_attitude_ctl.core.triggers import make_trigger

    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as e:
        raise ParameterError(f'--trigger-file {path}: {e}') from None
    sections = [v for k, v in (data or {}).items() if str(k).rstrip('/').endswith('attitude_controller')]
    params = (sections[0] or {}).get('ros__parameters', {}) if sections else {}
    trigger = params.get('trigger')
    if not trigger:
        raise ParameterError(f'--trigger-file {path}: no attitude_controller section with a trigger parameter')
    prefix = f'{trigger}.'
    values = {k[len(prefix) :]: v for k, v in params.items() if k.startswith(prefix)}
    make_trigger(trigger, values)  # refuse a bad name or value here, with its reason
    return trigger, values


def fmt(v: Any, nd: int = 3) -> str:
    """A number for a text table: '-' for None, nd decimals for a float."""
    if v is None:
        return '-'
    if isinstance(v, float):
        return f'{v:.{nd}f}'
    return str(v)


def key_values(items: list[str] | None) -> dict[str, Any]:
    """['k=v', ...] with YAML-typed values."""
    import yaml

    out = {}
    for item in items or []:
        if '=' not in item:
            raise ValueError(f'expected KEY=VALUE, got {item!r}')
        k, v = item.split('=', 1)
        out[k] = yaml.safe_load(v)
    return out


def loop_text(name: str, loop: dict[str, Any]) -> str:
    """One loop's sampling: samples, missed and late ones, jitter."""
    p50, p99 = loop['jitter_p50_s'], loop['jitter_p99_s']
    jitter = '-' if p50 is None else f'{1e3 * p50:.2f}/{1e3 * p99:.2f} ms'
    return (
        f'  {name}: {loop["samples"]} samples, missed {loop["missed"]} ({100 * loop["missed_share"]:.1f} %), '
        f'late {loop["late"]}, jitter p50/p99 {jitter}'
    )


def flight_text(r: dict[str, Any]) -> str:
    """One flight's report (``sim``, ``fly``) as text."""
    tr, c = r['tracking'], r['control']
    head = f'scenario {r.get("scenario")}  mode {r["mode"]}  duration {r["duration_s"]:.1f} s'
    if r.get('clock'):
        head += f'  clock {r["clock"]}'
    if r.get('rtf'):
        head += f'  rtf {r["rtf"]:.3f}'
    rows = [head]
    for topic, t in r.get('topics', {}).items():
        rows.append(f'  {topic:<18} {t["count"]:>7} msgs  {t["rate_hz"]:8.1f} Hz')
    rows.append(
        f'  control: sent {c["sent"]} (trigger {fmt(c["events"])}, heartbeat {fmt(c["heartbeats"])}), '
        f'inter-event min/mean/max {fmt(c["min_inter_event_s"])}/{fmt(c["mean_inter_event_s"])}/'
        f'{fmt(c["max_inter_event_s"])} s'
    )
    for name, loop in (r.get('loops') or {}).items():
        if loop:
            rows.append(loop_text(name, loop))
    if tr:
        rows.append(
            f'  tracking: rms {tr["rms_m"]:.4f} m, max {tr["max_m"]:.4f} m, rms xyz '
            f'{", ".join(f"{v:.4f}" for v in tr["rms_xyz_m"])} m'
        )
        rows.append(
            f'  steady state (t >= {tr["steady_state_window_s"][0]:.0f} s) mean |e| xyz '
            f'{", ".join(f"{v:.4f}" for v in tr["steady_state_xyz_m"])} m'
        )
    rows += failsafe_lines(r.get('failsafe'))
    return '\n'.join(rows)


def failsafe_lines(fs: dict[str, Any] | None) -> list[str]:
    """What the failsafes did in a flight (docs/failsafes.md), nothing when none engaged."""
    if not fs:
        return []
    rows = []
    att = {k: v for k, v in (fs.get('attitude_controller') or {}).items() if k not in ('state', 'sent', 'nominal')}
    if any(att.values()):
        engaged = ', '.join(f'{k} {v}x' for k, v in att.items() if v)
        rows.append(f'  failsafe: attitude loop {engaged}, ends {fs["attitude_controller"].get("state")}')
    pos = fs.get('position_controller') or {}
    if any(pos.values()):
        rows.append('  failsafe: position loop ' + ', '.join(f'{k} {v}x' for k, v in pos.items() if v))
    plant = fs.get('plant') or {}
    if plant.get('motors_off'):
        rows.append(f'  failsafe: plant motors off {plant["motors_off"]}x (no control for its timeout)')
    if plant.get('crashed'):
        c = plant['crashed']
        rows.append(
            f'  CRASHED at t = {c["t_s"]:.2f} s, touchdown {c["speed_m_s"]:.2f} m/s, tilt {c["tilt_rad"]:.2f} rad'
        )
    return rows
