"""Who gets in (docs/reliability.md): a flight on one domain and a participant on another do not
hear each other, either way, with discovery on localhost (what ./quad fly and the tests set)."""

import threading

import pytest

from quad_lab.core.scenarios import get_scenario
from quad_msgs_util import interfaces
from quad_runner.graph import domain_lease, fly
from quad_testkit.faults import InputStorm


class Listener:
    """Counts what arrives on the vehicle's topics on one domain, in its own thread."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from geometry_msgs.msg import WrenchStamped
        from nav_msgs.msg import Odometry
        from rclpy.executors import SingleThreadedExecutor

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('isolation_listener', context=self.context)
        self.heard = {interfaces.ODOM: 0, interfaces.CONTROL: 0}
        for topic, cls in ((interfaces.ODOM, Odometry), (interfaces.CONTROL, WrenchStamped)):
            self.node.create_subscription(cls, topic, lambda _m, t=topic: self._count(t), interfaces.MONITOR_QOS)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _count(self, topic: str) -> None:
        self.heard[topic] += 1

    def _spin(self) -> None:
        while self.running:
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        import rclpy

        self.running = False
        self.thread.join()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.mark.graph
def test_a_flight_and_another_domain_hear_nothing_of_each_other(tmp_path):
    listeners = []

    def intrude(view):
        listeners.append(Listener(view.domain))  # on the flight's own domain: shows the listener works
        storm.go()  # up before the flight: its 3 s fall inside the flight, however slow its start

    with domain_lease() as storm_domain, domain_lease() as other:
        elsewhere = Listener(other)
        storm = InputStorm(storm_domain, 200.0, 3.0, False, on_signal=True).start().wait_ready()
        try:
            f = fly(get_scenario('demo'), 'periodic', 6.0, workdir=tmp_path / 'run', actions=[(1.0, intrude)])
        except BaseException:
            storm.stop()
            raise
        finally:
            for listener in (elsewhere, *listeners):
                listener.close()
        sent = storm.join(30)
    assert min(sent.values()) > 300, sent  # the other domain was busy on the same topic names
    assert min(listeners[0].heard.values()) > 100, listeners[0].heard
    assert elsewhere.heard == {interfaces.ODOM: 0, interfaces.CONTROL: 0}
    plant, attitude = f.node_stats['plant'], f.node_stats['attitude_controller']
    assert plant['second_publisher_episodes'] == 0 and attitude['second_publisher_episodes'] == 0
    # What the storm sends, none of the flight's own messages is: malformed, in another frame,
    # ahead of the clock. (Stale ones are the flight's own on a loaded machine: a busy node's
    # backlog of odometry.)
    foreign = ('odom', 'odom_frame', 'odom_future', 'setpoint', 'setpoint_frame', 'setpoint_future')
    assert not any(attitude.get(f'dropped_{k}') for k in foreign), attitude
    assert not any(n for k, n in plant['dropped'].items() if k != 'control_stale'), plant
    assert not any(n for k, n in f.node_stats['position_controller']['dropped'].items() if k != 'odom_stale')
