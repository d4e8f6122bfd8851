"""What one odometry message costs a node, through the message class and as bytes, same run.

    ./quad python bench/odometry_codec.py [--out bench/odometry_codec.json]

receive: rclpy's deserialize_message + odom_from_msg, against parse_odometry + measurement_of
(what the loops do since docs/architecture.md, odometry on the wire); send: odom_to_msg +
serialize_message, against odom_to_cdr (what the plant does). Microseconds per message, the
best of five repeats of 20,000 calls each.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message

from quad_core.rotations import euler_to_quat
from quad_core.state import Measurement
from quad_msgs_util import interfaces
from quad_msgs_util.odometry_cdr import OdometryEncoder, parse_odometry

HERE = Path(__file__).resolve().parent


def per_call_us(fn, calls: int = 20_000, repeats: int = 5) -> float:
    best = float('inf')
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, time.perf_counter() - t0)
    return 1e6 * best / calls


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--out', type=Path, default=HERE / 'odometry_codec.json')
    args = ap.parse_args()
    q = euler_to_quat(np.array([[0.1, -0.2, 1.3]]))
    m = Measurement(12.5, np.array([[1.0, -2.0, 3.0]]), np.array([[0.4, 0.5, -0.1]]), q, np.array([[0.1, 0.2, 0.3]]))
    raw = serialize_message(interfaces.odom_to_msg(m, 12.5))
    encoder = OdometryEncoder(interfaces.WORLD_FRAME, interfaces.BODY_FRAME)

    def receive_bytes():
        f = parse_odometry(raw)
        return interfaces.measurement_of(f.stamp_s, f.pose, f.twist)

    result = {
        'receive_message_class_us': per_call_us(lambda: interfaces.odom_from_msg(deserialize_message(raw, Odometry))),
        'receive_bytes_us': per_call_us(receive_bytes),
        'send_message_class_us': per_call_us(lambda: serialize_message(interfaces.odom_to_msg(m, 12.5))),
        'send_bytes_us': per_call_us(lambda: interfaces.odom_to_cdr(m, 12.5, encoder)),
        'machine': f'{platform.processor() or platform.machine()}, Python {platform.python_version()}',
        'date': time.strftime('%Y-%m-%d'),
    }
    for way in ('receive', 'send'):
        slow, fast = result[f'{way}_message_class_us'], result[f'{way}_bytes_us']
        print(f'{way}: message class {slow:.1f} us, bytes {fast:.1f} us ({slow / fast:.1f}x)')
    args.out.write_text(json.dumps(result, indent=1) + '\n')


if __name__ == '__main__':
    main()
