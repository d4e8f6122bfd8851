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
from pathlib import Path

from run_all import machine

from quad_testkit.faults import NetworkError, fly_over_lossy_network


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
                        r = fly_over_lossy_network(mode, loss, reliability, args.seconds, Path(tmp))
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
