"""Start-up: how long from process start to ready, idle and beside busy processes.

    ./quad python bench/startup.py [--repeats 3] [--busy 4] [--out bench/startup.json]

Ready means: for ``./quad --help`` the help printed (the process exited), for ``./quad sim`` a
one-second hover flown and its report printed; for each node, started as ``ros2 run`` starts it
(its installed executable with the shipped ``demo_event.yaml``), its first message on its output
heard by this process: the plant's ``odom``, then with the plant running the position loop's
``attitude_setpoint``, then with both running the attitude loop's ``control``. Each is measured
--repeats times idle and as often beside --busy CPU-bound processes (``python3 -c 'while 1:
pass'``). The first start after a build also compiles the kernels' cache; it is reported apart
(``cold``) and never counted in the warm figures. Targets (docs/results.md, "Start-up"):
``./quad --help`` at most 0.5 s, each node's first message at most 1.5 s, idle and warm. The
first row, a process that only imports rclpy and numba, is the floor every node starts from.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from run_all import machine

from quad_cascade.nodes import CASCADE
from quad_msgs_util import interfaces
from quad_runner.graph import domain_lease, executable, graph_env

ROOT = Path(__file__).resolve().parents[1]
OUTPUTS = {
    'plant': interfaces.ODOM,
    'position_controller': interfaces.ATTITUDE_SETPOINT,
    'attitude_controller': interfaces.CONTROL,
}
FIRST_MESSAGE_WAIT_S = 120.0


def command_s(args: list[str]) -> float:
    """Seconds from the start of args to its exit (it must succeed)."""
    t0 = time.perf_counter()
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


class FirstMessages:
    """A subscriber on every cascade output of one domain, noting when each first spoke."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        os.environ['ROS_DOMAIN_ID'] = str(domain)
        os.environ.update({k: v for k, v in graph_env(domain).items() if k.startswith(('ROS_', 'FASTDDS', 'RMW'))})
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('startup_bench', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.heard: dict[str, float] = {}
        from geometry_msgs.msg import WrenchStamped
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import JointState

        types = {interfaces.ODOM: Odometry, interfaces.ATTITUDE_SETPOINT: JointState, interfaces.CONTROL: WrenchStamped}
        for topic, msg_type in types.items():
            self.node.create_subscription(
                msg_type, topic, lambda _m, t=topic: self.heard.setdefault(t, time.perf_counter()), 10
            )

    def wait(self, topic: str, since: float) -> float:
        deadline = time.monotonic() + FIRST_MESSAGE_WAIT_S
        while topic not in self.heard:
            if time.monotonic() > deadline:
                raise RuntimeError(f'nothing on {topic} within {FIRST_MESSAGE_WAIT_S:g} s')
            self.executor.spin_once(timeout_sec=0.005)
        return self.heard[topic] - since

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def cascade_start_s(params_file: Path) -> dict[str, float]:
    """Each node's seconds from its start to its first output, started in the cascade's order."""
    out, procs = {}, []
    with domain_lease() as domain:
        listener = FirstMessages(domain)
        try:
            for spec in sorted(CASCADE, key=lambda n: list(OUTPUTS).index(n.name)):  # inputs first
                args = [executable(spec.package, spec.executable), '--ros-args', '--params-file', str(params_file)]
                t0 = time.perf_counter()
                procs.append(
                    subprocess.Popen(args, env=graph_env(domain), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                )
                out[spec.name] = listener.wait(OUTPUTS[spec.name], t0)
        finally:
            for p in reversed(procs):
                p.send_signal(2)
            for p in procs:
                try:
                    p.wait(30)
                except subprocess.TimeoutExpired:
                    p.kill()
            listener.close()
    return out


def one_round(params_file: Path) -> dict[str, float]:
    quad = str(ROOT / 'quad')
    row = {'floor: python -c "import rclpy, numba"': command_s([sys.executable, '-c', 'import rclpy, numba'])}
    row['quad --help'] = command_s([quad, '--help'])
    row['quad sim (1 s hover)'] = command_s([quad, 'sim', '--scenario', 'hover', '--duration', '1', '--json'])
    row.update(cascade_start_s(params_file))
    return row


@contextmanager
def busy(n: int):
    hogs = [subprocess.Popen([sys.executable, '-c', 'while 1: pass']) for _ in range(n)]
    try:
        yield
    finally:
        for h in hogs:
            h.kill()
            h.wait()


def summary(rows: list[dict[str, float]]) -> dict[str, dict[str, float]]:
    return {k: {'median_s': statistics.median(r[k] for r in rows), 'max_s': max(r[k] for r in rows)} for k in rows[0]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--busy', type=int, default=4)
    ap.add_argument('--out', default=str(ROOT / 'bench' / 'startup.json'))
    args = ap.parse_args()
    from ament_index_python.packages import get_package_share_directory

    params_file = Path(get_package_share_directory('quad_bringup')) / 'config' / 'demo_event.yaml'
    os.environ['QUAD_SKIP_SETUP'] = '1'  # ./quad's own up-to-date check is timed once, below
    cold = one_round(params_file)
    idle = [one_round(params_file) for _ in range(args.repeats)]
    with busy(args.busy):
        loaded = [one_round(params_file) for _ in range(args.repeats)]
    os.environ.pop('QUAD_SKIP_SETUP')
    with_check = statistics.median(command_s([str(ROOT / 'quad'), '--help']) for _ in range(args.repeats))
    result = {
        'machine': machine(),
        'command': ' '.join(['./quad python bench/startup.py', *sys.argv[1:]]),
        'cold': cold,
        'idle': summary(idle),
        f'beside {args.busy} busy': summary(loaded),
        'quad --help with the setup check (idle, median s)': with_check,
    }
    Path(args.out).write_text(json.dumps(result, indent=2) + '\n')
    width = max(len(k) for k in cold)
    print(f'{"":<{width}}  {"cold":>6}  {"idle med":>8}  {"idle max":>8}  {"busy med":>8}  {"busy max":>8}')
    for k in cold:
        i, b = result['idle'][k], result[f'beside {args.busy} busy'][k]
        print(
            f'{k:<{width}}  {cold[k]:6.2f}  {i["median_s"]:8.2f}  {i["max_s"]:8.2f}'
            f'  {b["median_s"]:8.2f}  {b["max_s"]:8.2f}'
        )
    print(f'./quad --help with the setup check, idle: {with_check:.2f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
