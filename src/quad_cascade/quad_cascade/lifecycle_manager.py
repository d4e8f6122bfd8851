"""lifecycle_manager: brings managed nodes up and down in order, as a stack's lifecycle manager
(Nav2's, say) does, for a cascade started with ``lifecycle:=true`` (docs/lifecycle.md).

    ros2 run quad_cascade lifecycle_manager --ros-args -p node_names:="['plant', 'attitude_controller']"

With ``autostart`` (default) it configures every node of ``node_names`` in order, then activates
them in the same order; ``~/startup``, ``~/pause`` (deactivate, in reverse order), ``~/resume``
(activate) and ``~/shutdown`` (deactivate and shut down, in reverse order) are
std_srvs/Trigger services. A transition that fails stops the sequence: the response (and one log
line) names the node and the transition; the node's own log says why. ``~/managed_state``
(std_msgs/String, latched) is ``starting``, ``active``, ``paused``, ``failed: ...`` or ``shut down``.
"""

from __future__ import annotations

import threading
import time
from typing import Any

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger

from quad_cascade.settings import LifecycleManagerSettings
from quad_msgs_util import interfaces
from quad_node_framework.lifecycle import ANSWER_ATTEMPT_S, GOAL_OF
from quad_node_framework.node_support import declare_settings, run_node, stop_requested

# (transition, its label, the states (lifecycle_msgs/State labels) in which a node is left as it is)
CONFIGURE = (Transition.TRANSITION_CONFIGURE, 'configure', {'inactive', 'active'})
ACTIVATE = (Transition.TRANSITION_ACTIVATE, 'activate', {'active'})
DEACTIVATE = (Transition.TRANSITION_DEACTIVATE, 'deactivate', {'inactive', 'unconfigured', 'finalized'})
SHUTDOWN_FROM = {
    'inactive': Transition.TRANSITION_INACTIVE_SHUTDOWN,
    'unconfigured': Transition.TRANSITION_UNCONFIGURED_SHUTDOWN,
}
APPEAR_LOG_S = 10.0  # how often it says which node it still waits for
STOP_LOOK_S = 0.1  # how often a wait looks whether the manager is being stopped


class LifecycleManager(Node):
    def __init__(self, **node_options: Any) -> None:
        super().__init__('lifecycle_manager', **node_options)
        settings = declare_settings(self, LifecycleManagerSettings)
        self.node_names, self.autostart = settings.node_names, settings.autostart
        self.timeout_s = settings.transition_timeout_s
        self.group = ReentrantCallbackGroup()
        self.change = {
            n: self.create_client(ChangeState, f'{n}/change_state', callback_group=self.group) for n in self.node_names
        }
        self.get = {
            n: self.create_client(GetState, f'{n}/get_state', callback_group=self.group) for n in self.node_names
        }
        self.state_pub = self.create_publisher(String, '~/managed_state', interfaces.VEHICLE_STATE_QOS)
        self.busy = threading.Lock()
        for name, sequence in (
            ('startup', self.startup),
            ('pause', self.pause),
            ('resume', self.resume),
            ('shutdown', self.shutdown),
        ):
            self.create_service(Trigger, f'~/{name}', self._service(sequence), callback_group=self.group)
        if self.autostart:
            self._autostart = self.create_timer(0.0, self._on_autostart, callback_group=self.group)
        self.say('starting' if self.autostart else 'waiting for ~/startup')
        then = 'configuring and activating them' if self.autostart else 'waiting for ~/startup'
        self.get_logger().info(f'managing {", ".join(self.node_names)}: {then}')

    def _on_autostart(self) -> None:
        self._autostart.cancel()
        self.run(self.startup)

    def _service(self, sequence: Any) -> Any:
        def handle(request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
            response.success, response.message = self.run(sequence)
            return response

        return handle

    def run(self, sequence: Any) -> tuple[bool, str]:
        """One sequence at a time; its outcome in one line (and on ~/managed_state)."""
        if not self.busy.acquire(blocking=False):
            return False, 'another sequence is under way'
        try:
            ok, said = sequence()
        finally:
            self.busy.release()
        (self.get_logger().info if ok else self.get_logger().error)(said)
        self.say(said if ok else f'failed: {said}')
        return ok, said

    def startup(self) -> tuple[bool, str]:
        problem = self.each(CONFIGURE, self.node_names) or self.each(ACTIVATE, self.node_names)
        return (False, problem) if problem else (True, 'active')

    def pause(self) -> tuple[bool, str]:
        problem = self.each(DEACTIVATE, reversed(self.node_names))
        return (False, problem) if problem else (True, 'paused')

    def resume(self) -> tuple[bool, str]:
        problem = self.each(ACTIVATE, self.node_names)
        return (False, problem) if problem else (True, 'active')

    def shutdown(self) -> tuple[bool, str]:
        names = list(reversed(self.node_names))
        problem = self.each(DEACTIVATE, names)
        for name in [] if problem else names:
            state = self.state_of(name)
            if state in SHUTDOWN_FROM and not self.transit(name, SHUTDOWN_FROM[state]):
                problem = f'shutdown of {name} failed (from {state}; its log says why)'
                break
        return (False, problem) if problem else (True, 'shut down')

    def each(self, step: tuple[int, str, set[str]], names: Any) -> str | None:
        """Take step on every node in turn (one in a state the step leaves alone is skipped);
        the first failure as one line, or None."""
        transition, label, leave_alone = step
        for name in names:
            state = self.state_of(name)
            if state is None:
                return f'{name} did not answer get_state within {self.timeout_s:g} s'
            if stop_requested():
                return 'stopped'
            if state in leave_alone:
                continue
            if not self.transit(name, transition):
                return f'{label} of {name} failed (from {state}; its log says why)'
        return None

    def transit(self, name: str, transition: int) -> bool:
        """Whether the node took the transition. Unanswered (a response lost, GOAL_OF), its state
        says whether it did; a node still where it was is asked again."""
        deadline = time.monotonic() + self.timeout_s
        request = ChangeState.Request(transition=Transition(id=transition))
        while time.monotonic() < deadline and not stop_requested():
            response = self.wait(self.change[name], request, ANSWER_ATTEMPT_S)
            if response is not None:
                return response.success
            if self.state_of(name) == GOAL_OF[transition]:
                return True
        return False

    def state_of(self, name: str) -> str | None:
        """The node's state label, asked again while unanswered; None after transition_timeout_s."""
        deadline = time.monotonic() + self.timeout_s
        while time.monotonic() < deadline and not stop_requested():
            response = self.wait(self.get[name], GetState.Request(), ANSWER_ATTEMPT_S)
            if response is not None:
                return response.current_state.label
        return None

    def wait(self, client: Any, request: Any, answer_s: float) -> Any:
        """The response, or None when the node did not answer within answer_s or the manager is
        stopped. A node that has not appeared yet is waited for as long as it takes (a node's
        first start on a busy machine can take tens of seconds), said every APPEAR_LOG_S. This
        runs in a callback of a multi-threaded executor, which takes the response on another
        thread."""
        said = time.monotonic()
        while not client.wait_for_service(timeout_sec=STOP_LOOK_S):
            if stop_requested():
                return None
            if time.monotonic() - said >= APPEAR_LOG_S:
                said = time.monotonic()
                self.get_logger().info(f'waiting for {client.srv_name}')
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _f: done.set())
        if not done.wait(answer_s):
            client.remove_pending_request(future)
            return None
        return future.result()

    def say(self, state: str) -> None:
        self.state_pub.publish(String(data=state))

    def close(self) -> None:
        """Nothing to flush: the managed nodes keep the state they were left in."""


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(LifecycleManager, args, executor_kind='multi'))


if __name__ == '__main__':
    main()
