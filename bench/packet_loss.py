"""Packet loss between the cascade's processes: each node in its own network namespace.

    ./quad python bench/packet_loss.py [--loss 0,5,20] [--seconds 10] [--out bench/packet_loss.json]

The plant (with the recorder), the position loop and the attitude loop each run in a network
namespace of their own, joined by veth pairs on a bridge; Fast DDS on UDPv4 only (no shared
memory), discovery by multicast on the bridge. nftables in each namespace drops LOSS % of the
UDP packets it receives (numgen random; tc netem is not in this kernel). For each loss, in
periodic and event mode, with the plant's control subscription reliable and best effort: the
commands lost (sent by the attitude loop, never taken by the plant), the command latency at
the plant (p50, p99), heartbeats, failsafe engagements and the tracking RMS from the bag.
Needs root, ip and nft (apt install nftables); without them it says so and exits 1.
Results: docs/reliability.md.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from run_all import machine

from quad_bringup.core.scenarios import get_scenario
from quad_bringup.faults import LossyNetwork, NetworkError
from quad_bringup.graph import Launch, domain_lease, graph_env, node_commands, read_node_stats, write_parameters
from quad_msgs_util.bag import report
from quad_msgs_util.bag.store import read_bag

FAILSAFE_COUNTERS = ('failsafe_descend', 'failsafe_landed', 'failsafe_odom_lost', 'failsafe_nominal')
WHERE = {'recorder': 'plant', 'plant': 'plant', 'attitude_controller': 'attitude', 'position_controller': 'position'}


def _wait_for_text(path: Path, text: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors='replace'):
            return
        time.sleep(0.1)
    raise RuntimeError(f'{path.name} never said {text!r} within {timeout_s:g} s')


def flight(mode: str, loss_pct: float, reliability: str, seconds: float, workdir: Path) -> dict:
    s = get_scenario('demo')
    # No runner's monitor here: each loop's first sample waits for its next stage and the recorder.
    extra = {
        'attitude_controller': {'wait_readers': 2},
        'position_controller': {'wait_readers': 2},
    }
    if reliability != 'reliable':
        extra['plant'] = {'control_reliability': reliability}
    params = write_parameters(s, mode, workdir, '', None, extra, False, True, seconds)
    commands = dict(node_commands(params, workdir, '', False, workdir / 'bag'))
    with domain_lease() as dom, LossyNetwork(('plant', 'position', 'attitude'), loss_pct) as net:
        env = {**graph_env(dom), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET', 'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
        launch = Launch(env, workdir, 60.0)
        try:
            for name in ('recorder', 'plant', 'attitude_controller', 'position_controller'):
                launch.spawn(name, net.command(WHERE[name], commands[name]))
                time.sleep(1.0)
            _wait_for_text(workdir / 'plant.log', 'first control command', 60.0)
            time.sleep(seconds)
            dropped = net.dropped_packets()
            launch.stop_in_order(recording=True)
        finally:
            launch.stop_all()
    stats = read_node_stats(workdir)
    att, pos, plant = (stats[k] or {} for k in ('attitude_controller', 'position_controller', 'plant'))
    rms = report.flight(read_bag(workdir / 'bag'))['tracking'].get('rms_m')
    return {
        'mode': mode,
        'loss_pct': loss_pct,
        'control_reliability': reliability,
        'packets_dropped': dropped,
        'commands_sent': att.get('sent'),
        'commands_taken': plant.get('control_received'),
        'commands_lost': (att.get('sent') or 0) - (plant.get('control_received') or 0),
        'latency_p50_ms': 1e3 * (plant.get('latency_p50_s') or 0.0),
        'latency_p99_ms': 1e3 * (plant.get('latency_p99_s') or 0.0),
        'heartbeats': att.get('heartbeats'),
        'failsafe': {
            k: v
            for k, v in att.items()
            if k.startswith('failsafe_') and isinstance(v, int) and k != 'failsafe_sent' and v
        },
        'position_failsafe': {k: v for k, v in (pos.get('failsafe') or {}).items() if v},
        'motors_off': plant.get('motors_off'),
        'crashed': plant.get('crashed'),
        'attitude_missed_share': (att.get('loop') or {}).get('missed_share'),
        'rms_m': rms,
        'exit_codes': launch.codes,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--loss', default='0,5,20', help='loss percentages, comma separated')
    ap.add_argument('--modes', default='periodic,event')
    ap.add_argument('--reliability', default='reliable,best_effort')
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--out', default=str(Path(__file__).with_name('packet_loss.json')))
    args = ap.parse_args()
    rows = []
    print('| loss | mode | control | sent | lost | latency p50/p99 (ms) | heartbeats | failsafes | RMS (m) |')
    print('|---|---|---|---|---|---|---|---|---|')
    for loss in (float(x) for x in args.loss.split(',')):
        for mode in args.modes.split(','):
            for reliability in args.reliability.split(','):
                with tempfile.TemporaryDirectory(prefix='quad-loss-') as tmp:
                    try:
                        r = flight(mode, loss, reliability, args.seconds, Path(tmp))
                    except NetworkError as e:
                        print(f'bench/packet_loss.py: {e}')
                        return 1
                rows.append(r)
                failsafes = {**r['failsafe'], **r['position_failsafe']}
                if r['motors_off']:
                    failsafes['motors_off'] = r['motors_off']
                print(
                    f'| {loss:g} % | {mode} | {reliability} | {r["commands_sent"]} | {r["commands_lost"]} | '
                    f'{r["latency_p50_ms"]:.1f} / {r["latency_p99_ms"]:.1f} | {r["heartbeats"]} | '
                    f'{failsafes or "none"}{", crashed" if r["crashed"] else ""} | {r["rms_m"]:.4f} |',
                    flush=True,
                )
    result = {'machine': machine(), 'seconds': args.seconds, 'rows': rows}
    Path(args.out).write_text(json.dumps(result, indent=1) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
