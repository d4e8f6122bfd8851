"""quad: the command line of quad-cascade (``./quad --help``)."""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from quad_msgs_util.core.metrics import reduction_pct
from quad_msgs_util.core.params import ParameterError

from .core.scenarios import DEFAULT_SCENARIO, SCENARIOS, Scenario, get_scenario

MODES = ('periodic', 'event')


def _scenario_help() -> str:
    return 'scenarios:\n' + '\n'.join(f'  {n:<12} {s.description}' for n, s in SCENARIOS.items())


def _scenario(args: argparse.Namespace) -> Scenario:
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
    return s.with_changes(**changes)


def _fmt(v: Any, nd: int = 3) -> str:
    if v is None:
        return '-'
    if isinstance(v, float):
        return f'{v:.{nd}f}'
    return str(v)


def _print_single(r: dict[str, Any]) -> None:
    tr, c = r['tracking'], r['control']
    print(f"scenario {r.get('scenario')}  mode {r['mode']}  duration {r['duration_s']:.1f} s"
          + (f"  rtf {r['rtf']:.3f}" if r.get('rtf') else ''))
    if 'topics' in r:
        for topic, t in r['topics'].items():
            print(f"  {topic:<18} {t['count']:>7} msgs  {t['rate_hz']:8.1f} Hz")
    print(f"  control: sent {c['sent']} (trigger {_fmt(c['events'])}, heartbeat {_fmt(c['heartbeats'])}), "
          f"inter-event min/mean/max {_fmt(c['min_inter_event_s'])}/{_fmt(c['mean_inter_event_s'])}/"
          f"{_fmt(c['max_inter_event_s'])} s")
    if tr:
        print(f"  tracking: rms {tr['rms_m']:.4f} m, max {tr['max_m']:.4f} m, rms xyz "
              f"{', '.join(f'{v:.4f}' for v in tr['rms_xyz_m'])} m")
        print(f"  steady state (t >= {tr['steady_state_window_s'][0]:.0f} s) mean |e| xyz "
              f"{', '.join(f'{v:.4f}' for v in tr['steady_state_xyz_m'])} m")


def cmd_scenarios(args: argparse.Namespace) -> int:
    print(_scenario_help())
    return 0


def cmd_sim(args: argparse.Namespace) -> int:
    from .core.lockstep import simulate
    s = _scenario(args)
    result = simulate(s, args.mode, duration_s=args.duration)
    report = result.report()
    if args.json:
        print(json.dumps(report))
    else:
        _print_single(report)
    return 0


def cmd_fly(args: argparse.Namespace) -> int:
    from .graph import fly
    s = _scenario(args)
    duration = args.duration if args.duration is not None else s.duration_s
    if not args.json:
        print(f'flying {s.name} in {args.mode} mode for {duration:g} s over ROS 2 ...', file=sys.stderr)
    flight = fly(s, args.mode, duration, workdir=args.workdir, rtf=args.rtf, namespace=args.namespace,
                 record=args.record)
    if args.json:
        print(json.dumps(flight.report))
    else:
        _print_single(flight.report)
    return 0 if all(c == 0 for c in flight.exit_codes.values()) else 1


def demo_table(periodic: dict[str, Any], event: dict[str, Any]) -> str:
    rows = []
    red = reduction_pct(periodic['control']['sent'], event['control']['sent'])
    rows.append(f"{'':<28}{'periodic':>14}{'event':>14}")
    for topic in periodic['topics']:
        rows.append(f"{'msgs on ' + topic:<28}{periodic['topics'][topic]['count']:>14}"
                    f"{event['topics'][topic]['count']:>14}")
    rows.append(f"{'control rate (Hz)':<28}{periodic['topics']['control']['rate_hz']:>14.1f}"
                f"{event['topics']['control']['rate_hz']:>14.1f}")
    rows.append(f"{'  of which heartbeats':<28}{_fmt(periodic['control']['heartbeats']):>14}"
                f"{_fmt(event['control']['heartbeats']):>14}")
    rows.append(f"{'tracking RMS (m)':<28}{periodic['tracking']['rms_m']:>14.4f}{event['tracking']['rms_m']:>14.4f}")
    rows.append(f"{'tracking max (m)':<28}{periodic['tracking']['max_m']:>14.4f}{event['tracking']['max_m']:>14.4f}")
    rows.append(f"{'min inter-event (s)':<28}{_fmt(periodic['control']['min_inter_event_s']):>14}"
                f"{_fmt(event['control']['min_inter_event_s']):>14}")
    rows.append(f"{'mean inter-event (s)':<28}{_fmt(periodic['control']['mean_inter_event_s']):>14}"
                f"{_fmt(event['control']['mean_inter_event_s']):>14}")
    rows.append(f"{'real-time factor':<28}{_fmt(periodic['rtf']):>14}{_fmt(event['rtf']):>14}")
    rows.append('')
    ratio = event['tracking']['rms_m'] / periodic['tracking']['rms_m'] if periodic['tracking']['rms_m'] else float('nan')
    rows.append(f'control messages saved by event mode: {red:.1f} %   (tracking RMS ratio event/periodic {ratio:.2f})')
    return '\n'.join(rows)


def cmd_demo(args: argparse.Namespace) -> int:
    from .graph import fly
    s = _scenario(args)
    duration = args.duration if args.duration is not None else s.duration_s
    results = {}
    codes_ok = True
    for mode in MODES:
        if not args.json:
            print(f'[demo] flying {s.name} over ROS 2, attitude loop {mode}, {duration:g} s ...', file=sys.stderr)
        flight = fly(s, mode, duration)
        results[mode] = flight.report
        codes_ok &= all(c == 0 for c in flight.exit_codes.values())
    red = reduction_pct(results['periodic']['control']['sent'], results['event']['control']['sent'])
    if args.json:
        print(json.dumps({'periodic': results['periodic'], 'event': results['event'], 'reduction_pct': red}))
    else:
        print(f'\nscenario {s.name}: {s.description}\n')
        print(demo_table(results['periodic'], results['event']))
    return 0 if codes_ok else 1


def cmd_params(args: argparse.Namespace) -> int:
    import yaml

    from .node_params import as_params_file, node_parameters
    s = _scenario(args)
    print(yaml.safe_dump(as_params_file(node_parameters(s, args.mode), args.namespace), sort_keys=False), end='')
    return 0


def cmd_describe(args: argparse.Namespace) -> int:
    from .describe import markdown
    print(markdown())
    return 0


def build_parser() -> argparse.ArgumentParser:
    from quad_attitude_ctl.core.base import inner_registry
    from quad_position_ctl.core.base import outer_registry

    parser = argparse.ArgumentParser(
        prog='quad', formatter_class=argparse.RawDescriptionHelpFormatter,
        description='quad-cascade: cascaded quadrotor control over ROS 2, periodic or event-triggered.',
        epilog=_scenario_help())
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')

    def common(p: argparse.ArgumentParser, mode: bool = True) -> None:
        p.add_argument('--scenario', default=DEFAULT_SCENARIO, choices=list(SCENARIOS), metavar='NAME',
                       help=f'scenario to run (default: {DEFAULT_SCENARIO}); see below')
        if mode:
            p.add_argument('--mode', default='periodic', choices=MODES,
                           help='attitude-loop transmissions: every sample, or on events (default: periodic)')
        p.add_argument('--duration', type=float, default=None, metavar='S',
                       help='seconds to fly (default: the scenario\'s)')
        p.add_argument('--outer', choices=sorted(outer_registry()), help='override the outer controller')
        p.add_argument('--inner', choices=sorted(inner_registry()), help='override the inner controller')
        p.add_argument('--seed', type=int, help='override the scenario seed')
        p.add_argument('--json', action='store_true', help='print one JSON object (keys in the README)')

    def add(name: str, help_: str, func: Any, description: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_, description=description, epilog=_scenario_help(),
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        p.set_defaults(func=func)
        return p

    p = add('sim', 'headless lockstep simulation (no ROS)', cmd_sim,
            'Fly a scenario headless in lockstep (deterministic for a seed) and print its metrics.')
    common(p)
    p = add('fly', 'fly a scenario over real ROS 2 topics', cmd_fly,
            'Start plant, position_controller and attitude_controller as separate processes on a fresh '
            'ROS_DOMAIN_ID (localhost only), fly, stop them with SIGINT, and report what crossed the topics.')
    common(p)
    p.add_argument('--workdir', help='keep parameter file, node logs and stats here (default: a temp dir)')
    p.add_argument('--rtf', type=float, metavar='F',
                   help='run on simulated time (use_sim_time), the plant publishing /clock at F x real time')
    p.add_argument('--namespace', default='', metavar='NS', help='push the whole vehicle into namespace NS')
    p.add_argument('--record', metavar='DIR', help='record the flight into the bag folder DIR (must not exist)')
    p = add('demo', 'fly periodic then event mode and compare', cmd_demo,
            'Fly the scenario over ROS 2 twice, attitude loop periodic then event-triggered, and print '
            'messages per topic, the reduction on control, tracking RMS and inter-event times.')
    common(p, mode=False)
    p = add('params', 'print a scenario as a ROS 2 parameter file', cmd_params,
            'Print the --params-file that gives plant, position_controller and attitude_controller the '
            'scenario (for ros2 run / ros2 launch on a normal ROS 2 install).')
    common(p)
    p.add_argument('--namespace', default='', metavar='NS', help='node names under this namespace')
    add('describe', 'print every node, controller, trigger and reference parameter', cmd_describe,
        'Print Markdown tables of the parameters: each node\'s own (read from the node) and every '
        'controller, trigger and reference schema.')
    add('scenarios', 'list the scenarios', cmd_scenarios, 'List the named scenarios.')
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, 'func', None):
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except ParameterError as e:
        print(f'quad: {e}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('quad: interrupted', file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 -- one readable line for graph failures
        from .graph import GraphError
        if isinstance(e, GraphError):
            print(f'quad: {e}', file=sys.stderr)
            return 1
        raise


if __name__ == '__main__':
    sys.exit(main())
