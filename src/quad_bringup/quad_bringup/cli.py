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
    width = max(len(n) for n in SCENARIOS) + 1
    return 'scenarios:\n' + '\n'.join(f'  {n:<{width}} {s.description}' for n, s in SCENARIOS.items())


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
          + (f"  clock {r['clock']}" if r.get('clock') else '')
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
    rtf = args.rtf if args.rtf is not None else s.graph_rtf
    if not args.json:
        clock = f'simulated time at {rtf:g} x real time' if rtf else 'wall time'
        print(f'flying {s.name} in {args.mode} mode for {duration:g} s over ROS 2 on {clock} ...', file=sys.stderr)
    flight = fly(s, args.mode, duration, workdir=args.workdir, rtf=rtf, namespace=args.namespace,
                 record=args.record)
    if args.json:
        print(json.dumps(flight.report))
    else:
        _print_single(flight.report)
    return 0 if all(c == 0 for c in flight.exit_codes.values()) else 1


def _short_scenario(name: str) -> str:
    """'001' names the scenario 'paper001'."""
    return f'paper{name}' if name.isdigit() else name


def cmd_montecarlo(args: argparse.Namespace) -> int:
    from . import mc_runner
    from .core.montecarlo import parse_controllers
    s = get_scenario(args.scenario)
    if args.runs < 1:
        raise ParameterError(f'--runs must be at least 1, got {args.runs}')
    if args.duration is not None and not args.duration > 0:
        raise ParameterError(f'--duration must be positive, got {args.duration}')
    controllers = parse_controllers(args.controllers, s)
    result = mc_runner.run(s, controllers, args.runs, args.seed, args.mode, args.duration,
                           args.workers, progress=None if not args.json else False)
    if args.plot:
        mc_runner.box_plots(result, args.plot)
    result.pop('_per_run')
    if args.json:
        print(json.dumps(result))
    else:
        print(mc_runner.table(result))
        if args.plot:
            print(f'box plots: {args.plot}')
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    import time as _time
    from . import reproduce
    papers = args.papers or list(reproduce.PAPERS)
    for paper in papers:
        if paper not in reproduce.PAPERS:
            raise ParameterError(f"unknown paper {paper!r} (known: {', '.join(reproduce.PAPERS)})")
    if args.runs < 1:
        raise ParameterError(f'--runs must be at least 1, got {args.runs}')
    out = args.out or f"out/reproduce_{_time.strftime('%Y%m%d_%H%M%S')}"
    if not args.json:
        print(f"reproducing paper(s) {', '.join(papers)}; figures in {out} ...", file=sys.stderr)
    result = reproduce.reproduce(papers, out, runs=args.runs, workers=args.workers,
                                 progress=sys.stderr.isatty() and not args.json)
    if args.json:
        print(json.dumps(result))
    else:
        print(reproduce.table(result))
        print(f"figures: {', '.join(result['figures'])}")
    return 0 if result['all_met'] else 1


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
    """Both flights recorded to bags; the table is built from the two bags."""
    import time
    from pathlib import Path

    from quad_msgs_util.bag.report import flight as bag_flight
    from quad_msgs_util.bag.store import read_bag

    from .graph import fly
    s = _scenario(args)
    duration = args.duration if args.duration is not None else s.duration_s
    out = Path(args.out or time.strftime('out/demo_%Y%m%d_%H%M%S'))
    if out.exists():
        print(f'quad: {out} already exists (nothing is overwritten)', file=sys.stderr)
        return 2
    results = {}
    codes_ok = True
    for mode in MODES:
        if not args.json:
            print(f'[demo] flying {s.name} over ROS 2, attitude loop {mode}, {duration:g} s, '
                  f'recording {out / mode} ...', file=sys.stderr)
        flight = fly(s, mode, duration, record=out / mode)
        codes_ok &= all(c == 0 for c in flight.exit_codes.values())
        results[mode] = bag_flight(read_bag(out / mode, allow_incomplete=False), s.transient_s)
        results[mode]['scenario'] = s.name
        results[mode]['mode'] = mode
    red = reduction_pct(results['periodic']['control']['sent'], results['event']['control']['sent'])
    if args.json:
        print(json.dumps({'periodic': results['periodic'], 'event': results['event'], 'reduction_pct': red,
                          'bags': {m: str(out / m) for m in MODES}}))
    else:
        print(f'\nscenario {s.name}: {s.description}\n')
        print(demo_table(results['periodic'], results['event']))
        print(f'\nfrom the bags {out / "periodic"} and {out / "event"} '
              f'(./quad bag compare {out / "periodic"} {out / "event"})')
    return 0 if codes_ok else 1


def _bag_error(e: Exception) -> int:
    print(f'quad: {e}', file=sys.stderr)
    return 2


def cmd_bag(args: argparse.Namespace) -> int:
    from pathlib import Path

    from quad_msgs_util.bag import report
    from quad_msgs_util.bag.store import BagError, read_bag, repair
    try:
        if args.bag_command == 'repair':
            target = repair(args.bag)
            out: Any = {'repaired': str(target), 'messages': len(read_bag(target).messages)}
            text = f'wrote a finished copy: {target} ({out["messages"]} messages)'
        elif args.bag_command == 'compare':
            out = report.compare(read_bag(args.bag, allow_incomplete=False),
                                 read_bag(args.other, allow_incomplete=False), args.transient)
            text = _compare_text(out)
        elif args.bag_command == 'info':
            # info reports what even an unfinished bag holds, and says so on stderr (exit 1).
            bag = read_bag(args.bag)
            out = report.info(bag)
            print(json.dumps(out) if args.json else _info_text(out))
            if not bag.complete:
                print(f'quad: {bag.mcap_path} is unfinished ({bag.problem or "no summary"}): '
                      f'./quad bag repair {args.bag} writes a finished copy', file=sys.stderr)
                return 1
            return 0
        else:
            bag = read_bag(args.bag, allow_incomplete=False)
            if args.bag_command == 'traffic':
                out = report.traffic(bag)
                text = _traffic_text(out)
            elif args.bag_command == 'export':
                out = report.export(bag, Path(args.out or f'{bag.path}_csv'))
                text = '\n'.join(f'{t}: {f}' for t, f in out.items())
            else:
                out = report.plot(bag, Path(args.out or f'{bag.path}_plots'))
                text = '\n'.join(f'{k}: {f}' for k, f in out.items())
    except (BagError, OSError, ValueError) as e:
        return _bag_error(e)
    print(json.dumps(out) if args.json else text)
    return 0


def _info_text(i: dict) -> str:
    state = 'finished' if i['complete'] else f'UNFINISHED ({i["problem"] or "no summary"}; ./quad bag repair)'
    rows = [f"bag {i['path']}  ({state})", f"file {i['file']}",
            f"duration {i['duration_s']:.3f} s, {i['messages']} messages"]
    for t in i['topics']:
        rows.append(f"  {t['name']:<40} {t['type']:<45} {t['count']:>8}  {t['rate_hz']:8.1f} Hz")
    return '\n'.join(rows)


def _traffic_text(tr: dict) -> str:
    rows = [f"bag {tr['path']}, {tr['duration_s']:.2f} s"]
    for name, t in tr['topics'].items():
        rows.append(f"  {name:<40} {t['count']:>8} msgs {t['rate_hz']:8.1f} Hz {t['bytes']:>10} bytes")
    c = tr['control']
    if c:
        rows.append(f"  control: {c['sent']} sent (trigger {_fmt(c['events'])}, heartbeat {_fmt(c['heartbeats'])}), "
                    f"inter-event min/mean/max {_fmt(c['min_inter_event_s'])}/{_fmt(c['mean_inter_event_s'])}/"
                    f"{_fmt(c['max_inter_event_s'])} s")
    return '\n'.join(rows)


def _compare_text(c: dict) -> str:
    a, b = c['a'], c['b']
    rows = [f"A = {a['bag']} ({a['mode']})", f"B = {b['bag']} ({b['mode']})", '',
            f"{'':<28}{'A':>14}{'B':>14}"]
    for topic in a['topics']:
        rows.append(f"{'msgs on ' + topic:<28}{a['topics'][topic]['count']:>14}{b['topics'][topic]['count']:>14}")
    rows.append(f"{'tracking RMS (m)':<28}{_fmt(a['tracking'].get('rms_m'), 4):>14}{_fmt(b['tracking'].get('rms_m'), 4):>14}")
    rows.append(f"{'min inter-event (s)':<28}{_fmt(a['control']['min_inter_event_s']):>14}"
                f"{_fmt(b['control']['min_inter_event_s']):>14}")
    rows.append(f"{'heartbeats':<28}{_fmt(a['control']['heartbeats']):>14}{_fmt(b['control']['heartbeats']):>14}")
    rows.append('')
    rows.append(f"control messages: B sends {c['reduction_pct']:.1f} % fewer than A")
    return '\n'.join(rows)


def _key_values(items: list[str]) -> dict:
    import yaml
    out = {}
    for item in items or []:
        if '=' not in item:
            raise ValueError(f'expected KEY=VALUE, got {item!r}')
        k, v = item.split('=', 1)
        out[k] = yaml.safe_load(v)
    return out


def cmd_replay(args: argparse.Namespace) -> int:
    from quad_msgs_util.bag.store import BagError, read_bag

    from .replay import replay
    s = get_scenario(args.scenario)
    controller = args.controller or s.inner
    trigger = args.trigger or s.trigger
    # The scenario's own parameters apply to its own controller and trigger only.
    c_params = dict(s.inner_params) if controller == s.inner else {}
    t_params = dict(s.trigger_params) if trigger == s.trigger else {}
    try:
        c_params.update(_key_values(args.controller_param))
        t_params.update(_key_values(args.trigger_param))
        r = replay(read_bag(args.bag), controller, trigger, args.vehicle or s.vehicle,
                   args.rate or s.inner_rate_hz, c_params, t_params)
    except (BagError, OSError, ValueError, ParameterError) as e:
        return _bag_error(e)
    if args.json:
        print(json.dumps(r))
        return 0
    w = r['would_send']
    print(f"replayed {r['bag']}: {r['samples']} samples of {r['controller']} at {r['rate_hz']:g} Hz, trigger {r['trigger']}")
    print(f"  would send {w['sent']} (trigger {w['events']}, heartbeat {w['heartbeats']}); the flight sent "
          f"{r['recorded']['sent']}")
    print(f"  inter-event min/mean/max {_fmt(w['min_inter_event_s'])}/{_fmt(w['mean_inter_event_s'])}/"
          f"{_fmt(w['max_inter_event_s'])} s")
    d = r['command_difference']
    print('  held command minus recorded, rms: ' + ', '.join(f'{k} {v:.4g}' for k, v in d['rms'].items()))
    print('                               max: ' + ', '.join(f'{k} {v:.4g}' for k, v in d['max'].items()))
    return 0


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
    from quad_attitude_ctl.core.triggers import TRIGGERS as TRIGGER_NAMES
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
    p = add('montecarlo', 'many headless runs over parameter, disturbance and noise draws', cmd_montecarlo,
            'Fly RUNS draws of the scenario (mass, inertias and drag uniform within +-50 % of nominal, '
            'random step disturbances and onsets, fresh noise; papers.md 2.6) in one vectorised loop per '
            'chunk of 500 runs, chunks spread over worker processes, every controller on the same draws. '
            'Prints ISE per state, IADU per input and the share of runs within the steady-state spec.')
    p.add_argument('--scenario', default='paper001', type=_short_scenario, choices=list(SCENARIOS),
                   metavar='NAME', help='scenario (default paper001; 001 is short for paper001)')
    p.add_argument('--runs', type=int, default=1000, help='number of draws (default 1000)')
    p.add_argument('--controllers', default='', metavar='A,B,...',
                   help='cascades to compare on the same draws: a name flies it in both loops, '
                   'OUTER/INNER mixes (default: the scenario\'s; e.g. hinf001,rct002,pd)')
    p.add_argument('--seed', type=int, default=1, help='seed of the draws (default 1)')
    p.add_argument('--mode', default='periodic', choices=MODES, help='attitude-loop transmissions (default periodic)')
    p.add_argument('--duration', type=float, default=None, metavar='S', help="seconds per run (default: the scenario's)")
    p.add_argument('--workers', type=int, default=None, help='worker processes (default: one per core)')
    p.add_argument('--plot', metavar='FILE.png', help='write box plots of ISE, IADU and steady-state errors')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p = sub.add_parser('reproduce', help="each paper's headline result next to ours, with figures",
                       description="Run each paper's scenario headless and print one table: the paper's "
                       'reported figure, ours, and whether we meet it; write PNG figures like the paper\'s. '
                       'Exit status 1 when a target is missed. 001 runs the 1000-run Monte Carlo of three '
                       'cascades (a few minutes).')
    p.add_argument('papers', nargs='*', metavar='PAPER', help='000 001 002 003 (default: all)')
    p.add_argument('--runs', type=int, default=1000, help='Monte Carlo runs for 001 (default 1000)')
    p.add_argument('--workers', type=int, default=None, help='Monte Carlo worker processes (default: one per core)')
    p.add_argument('--out', metavar='DIR', help='folder for the figures (default out/reproduce_<time>)')
    p.add_argument('--json', action='store_true', help='print {"rows": [...], ...}')
    p.set_defaults(func=cmd_reproduce)
    p = add('fly', 'fly a scenario over real ROS 2 topics', cmd_fly,
            'Start plant, position_controller and attitude_controller as separate processes on a fresh '
            'ROS_DOMAIN_ID (localhost only), fly, stop them with SIGINT, and report what crossed the topics.')
    common(p)
    p.add_argument('--workdir', help='keep parameter file, node logs and stats here (default: a temp dir)')
    p.add_argument('--rtf', type=float, metavar='F',
                   help='run on simulated time (use_sim_time), the plant publishing /clock at F x real time '
                   "(default: the scenario's; the 1 kHz paper scenarios fly at 0.25)")
    p.add_argument('--namespace', default='', metavar='NS', help='push the whole vehicle into namespace NS')
    p.add_argument('--record', metavar='DIR', help='record the flight into the bag folder DIR (must not exist)')
    p = add('demo', 'fly periodic then event mode, record both, compare the bags', cmd_demo,
            'Fly the scenario over ROS 2 twice, attitude loop periodic then event-triggered, record each '
            'flight to a bag, and print from the two bags: messages per topic, the reduction on control, '
            'tracking RMS and inter-event times.')
    common(p, mode=False)
    p.add_argument('--out', metavar='DIR', help='new folder for the two bags (default: out/demo_<time>)')
    p = add('params', 'print a scenario as a ROS 2 parameter file', cmd_params,
            'Print the --params-file that gives plant, position_controller and attitude_controller the '
            'scenario (for ros2 run / ros2 launch on a normal ROS 2 install).')
    common(p)
    p.add_argument('--namespace', default='', metavar='NS', help='node names under this namespace')
    add('describe', 'print every node, controller, trigger and reference parameter', cmd_describe,
        'Print Markdown tables of the parameters: each node\'s own (read from the node) and every '
        'controller, trigger and reference schema.')
    add('scenarios', 'list the scenarios', cmd_scenarios, 'List the named scenarios.')

    bag = sub.add_parser('bag', help='read rosbag2 MCAP bags (no ROS graph needed)',
                         description='Inspect, count, compare, plot, export and repair bags.')
    bag_sub = bag.add_subparsers(dest='bag_command', metavar='SUBCOMMAND', required=True)
    for name, help_ in (('info', 'topics, types, counts, duration, rates'),
                        ('traffic', 'per topic count, rate and bytes; control split and inter-event times'),
                        ('plot', 'PNG figures: position, attitude, control with send instants, inter-event histogram'),
                        ('export', 'one CSV per topic'),
                        ('repair', 'write a finished copy of an unfinished bag beside it (never over it)'),
                        ('compare', 'two bags side by side: counts, reduction, tracking RMS')):
        p = bag_sub.add_parser(name, help=help_, description=help_)
        p.add_argument('bag', help='bag folder or .mcap file')
        if name == 'compare':
            p.add_argument('other', help='the second bag (the reduction is of B against A)')
            p.add_argument('--transient', type=float, default=5.0, metavar='S',
                           help='steady state starts this long after the first command (default 5)')
        if name in ('plot', 'export'):
            p.add_argument('--out', metavar='DIR', help='new folder for the files (default: BAG_plots / BAG_csv)')
        p.add_argument('--json', action='store_true', help='print one JSON object')
        p.set_defaults(func=cmd_bag)

    p = sub.add_parser('replay', help='re-drive an attitude controller and trigger from a bag (open loop)',
                       description='Feed the recorded odometry and setpoints to an attitude controller and '
                       'trigger and report what it would have sent: how many messages, when, and how far '
                       'its commands differ from the recorded ones.')
    p.add_argument('bag', help='bag folder or .mcap file (a recorded flight)')
    p.add_argument('--scenario', default=DEFAULT_SCENARIO, choices=list(SCENARIOS), metavar='NAME',
                   help=f'take controller, trigger, their parameters, vehicle and rate from this scenario '
                   f'(default {DEFAULT_SCENARIO}); the options below override')
    p.add_argument('--controller', choices=sorted(inner_registry()), help='inner controller')
    p.add_argument('--trigger', choices=sorted(TRIGGER_NAMES), help='trigger')
    p.add_argument('--vehicle', help='nominal vehicle of the controller')
    p.add_argument('--rate', type=float, metavar='HZ', help='sampling rate')
    p.add_argument('--trigger-param', action='append', metavar='KEY=VALUE', help='trigger parameter, repeatable')
    p.add_argument('--controller-param', action='append', metavar='KEY=VALUE', help='controller parameter')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(func=cmd_replay)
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
