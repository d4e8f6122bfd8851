"""``quad replay``: re-drive an attitude controller and trigger from a recorded flight (docs/bags.md)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from quad_core.params import ParameterError
from quad_lab.cli.common import INNER_NAMES, TRIGGER_NAMES, fmt, key_values, positive_float
from quad_lab.core.scenarios import DEFAULT_SCENARIO, SCENARIOS, get_scenario


def register(sub: Any) -> None:
    p = sub.add_parser(
        'replay',
        help='re-drive an attitude controller and trigger from a bag (open loop)',
        description='Feed the recorded odometry and setpoints to an attitude controller and '
        'trigger and report what it would have sent: how many messages, when, and how far '
        'its commands differ from the recorded ones.',
    )
    p.add_argument('bag', help='bag folder or .mcap file (a recorded flight)')
    p.add_argument(
        '--scenario',
        default=DEFAULT_SCENARIO,
        choices=list(SCENARIOS),
        metavar='NAME',
        help=f'take controller, trigger, their parameters, vehicle and rate from this scenario '
        f'(default {DEFAULT_SCENARIO}); the options below override',
    )
    p.add_argument('--controller', choices=INNER_NAMES, metavar='NAME', help='inner controller: %(choices)s')
    p.add_argument('--trigger', choices=TRIGGER_NAMES, metavar='NAME', help='trigger: %(choices)s')
    p.add_argument('--vehicle', help='nominal vehicle of the controller')
    p.add_argument('--rate', type=positive_float, metavar='HZ', help='sampling rate')
    p.add_argument('--trigger-param', action='append', metavar='KEY=VALUE', help='trigger parameter, repeatable')
    p.add_argument('--controller-param', action='append', metavar='KEY=VALUE', help='controller parameter')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from quad_bag.replay import replay
    from quad_bag.store import BagError, read_bag

    s = get_scenario(args.scenario)
    controller = args.controller or s.inner
    trigger = args.trigger or s.trigger
    # The scenario's own parameters apply to its own controller and trigger only.
    c_params = dict(s.inner_params) if controller == s.inner else {}
    t_params = dict(s.trigger_params) if trigger == s.trigger else {}
    try:
        c_params.update(key_values(args.controller_param))
        t_params.update(key_values(args.trigger_param))
        r = replay(
            read_bag(args.bag),
            controller,
            trigger,
            args.vehicle or s.vehicle,
            args.rate or s.inner_rate_hz,
            c_params,
            t_params,
        )
    except (BagError, OSError, ValueError, ParameterError) as e:
        print(f'quad: {e}', file=sys.stderr)
        return 2
    print(json.dumps(r) if args.json else replay_text(r))
    return 0


def replay_text(r: dict[str, Any]) -> str:
    w, d = r['would_send'], r['command_difference']
    return '\n'.join(
        [
            f'replayed {r["bag"]}: {r["samples"]} samples of {r["controller"]} at {r["rate_hz"]:g} Hz, '
            f'trigger {r["trigger"]}',
            f'  would send {w["sent"]} (trigger {w["events"]}, heartbeat {w["heartbeats"]}); the flight sent '
            f'{r["recorded"]["sent"]}',
            f'  inter-event min/mean/max {fmt(w["min_inter_event_s"])}/{fmt(w["mean_inter_event_s"])}/'
            f'{fmt(w["max_inter_event_s"])} s',
            f'  held command equal to the recorded one at {d["identical_samples"]} of {r["samples"]} samples '
            f'(inputs aligned by {r["alignment"].replace("_", " ")})',
            '  held command minus recorded, rms: ' + ', '.join(f'{k} {v:.4g}' for k, v in d['rms'].items()),
            '                               max: ' + ', '.join(f'{k} {v:.4g}' for k, v in d['max'].items()),
        ]
    )
