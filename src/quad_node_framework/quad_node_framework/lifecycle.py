"""Managed nodes: with ``lifecycle:=true`` a cascade node is an rclpy lifecycle node that a
lifecycle manager brings up with ``~/change_state`` (docs/lifecycle.md).

- configure: declares and validates the parameters and creates the node's publishers,
  subscriptions, services and timers (what a plain node does in its constructor);
- activate: checks the parameter groups whose whole-group rules were deferred while the node was
  inactive, then starts sampling and publishing; a refused activate leaves the node inactive
  and says why in one line;
- deactivate: stops sampling and publishing (what happens downstream is each input's failsafe);
- cleanup, shutdown: destroy everything configure created; after shutdown the process exits.

Without ``lifecycle`` (the default) the node configures and activates itself at construction.
"""

from __future__ import annotations

import traceback

from lifecycle_msgs.msg import Transition
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn

from quad_core.params import ParameterError

SUCCESS = TransitionCallbackReturn.SUCCESS
FAILURE = TransitionCallbackReturn.FAILURE

UNCONFIGURED, INACTIVE, ACTIVE, FINALIZED = 'unconfigured', 'inactive', 'active', 'finalized'
# lifecycle_msgs/Transition id -> the state a node is in once that transition succeeded: how a
# manager whose request went unanswered learns whether it was taken. A service response can be
# lost while the server has not yet discovered the client's reader (the two topics of a ROS 2
# service match separately; seen here on a loaded machine).
GOAL_OF = {
    Transition.TRANSITION_CONFIGURE: INACTIVE,
    Transition.TRANSITION_CLEANUP: UNCONFIGURED,
    Transition.TRANSITION_ACTIVATE: ACTIVE,
    Transition.TRANSITION_DEACTIVATE: INACTIVE,
    Transition.TRANSITION_UNCONFIGURED_SHUTDOWN: FINALIZED,
    Transition.TRANSITION_INACTIVE_SHUTDOWN: FINALIZED,
    Transition.TRANSITION_ACTIVE_SHUTDOWN: FINALIZED,
}
ANSWER_ATTEMPT_S = 5.0  # a request unanswered this long is asked again (or its outcome looked up)

# (the node's entity list, the method that destroys one of its entities)
_ENTITY_KINDS = (
    ('publishers', 'destroy_publisher'),
    ('subscriptions', 'destroy_subscription'),
    ('services', 'destroy_service'),
    ('clients', 'destroy_client'),
    ('timers', 'destroy_timer'),
)


def sync_problem(managed: bool, sync: bool) -> str | None:
    """Why a managed node cannot fly on synchronous time (one line), or None."""
    if managed and sync:
        return (
            'lifecycle:=true flies on wall or paced simulated time, not sync:=true '
            '(a node held inactive would hold simulated time)'
        )
    return None


class ManagedNode(LifecycleNodeMixin):
    """The lifecycle half of QuadNode. A node that can be managed calls start_managed() at the
    end of its constructor and builds itself in configure(); the transitions call that and the
    on_activated hook. A plain node (recorder, player) never calls it and is
    active from its constructor on."""

    configured = True
    active = True
    finalized = False
    managed = False

    def configure(self) -> None:
        """Declare parameters and create entities (nodes that can be managed override)."""

    def on_activated(self) -> None:
        """Sampling resumes: nodes re-anchor clocks and re-initialise what integrates."""

    def lifecycle_state(self) -> str:
        if self.finalized:
            return FINALIZED
        if not self.configured:
            return UNCONFIGURED
        return ACTIVE if self.active else INACTIVE

    def start_managed(self) -> None:
        """Configure and activate now, or with lifecycle:=true wait unconfigured for a manager."""
        from quad_node_framework.node_support import declare  # cycle: node_support's QuadNode uses this mixin

        self.managed = declare(
            self,
            'lifecycle',
            False,
            'managed node (lifecycle_msgs): start unconfigured and wait for configure and activate on ~/change_state',
        )
        if not self.managed:
            self.configure()
            return
        self.configured = self.active = False
        LifecycleNodeMixin.__init__(self)
        self._base_entities = {kind: set(map(id, getattr(self, kind))) for kind, _ in _ENTITY_KINDS}
        self._base_clock_fields = list(self.clock_fields)
        self.get_logger().info('unconfigured: waiting for configure and activate (~/change_state)')

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.configure()
            problem = self._sync_problem()
            if problem:
                raise ParameterError(problem)
        except Exception as e:  # the node stays unconfigured whatever went wrong
            from quad_node_framework.node_support import StartupError  # cycle, as in start_managed

            expected = isinstance(e, (StartupError, ParameterError))
            self.get_logger().error(f'configure failed: {_one_line(e)}' + ('' if expected else traceback.format_exc()))
            self._release()
            return FAILURE
        self.configured = True
        self.live.defer_group_rules = True
        self.get_logger().info('configured: inactive')
        return SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        problem = self.live.apply_deferred()
        if problem:
            self.get_logger().error(f'activate refused: {problem}')
            return FAILURE
        self.live.defer_group_rules = False
        self.active = True
        if self.timing is not None:
            self.timing.resume(self.clock_s())
        self.on_activated()
        self.get_logger().info('active')
        return SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.active = False
        self.live.defer_group_rules = True
        self.get_logger().info('deactivated: inactive, nothing sampled or sent')
        return SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self.get_logger().info('cleaned up: unconfigured')
        return SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.configured:
            self.active = False
            self.close()
            self._release()
        self.finalized = True
        self.get_logger().info('shut down: finalized, the process exits')
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        return SUCCESS

    def _sync_problem(self) -> str | None:
        return sync_problem(self.managed, self.has_parameter('sync') and self.get_parameter('sync').value)

    def _release(self) -> None:
        """Destroy every entity configure created; the parameters stay declared with their values
        (a later configure takes them up again), their live groups go."""
        for kind, destroy in _ENTITY_KINDS:
            base = self._base_entities[kind]
            for entity in [e for e in getattr(self, kind) if id(e) not in base]:
                getattr(self, destroy)(entity)
        self.live.forget_groups()
        self.clock_fields = list(self._base_clock_fields)
        self.reset_inputs()
        self.configured = self.active = False


def _one_line(e: BaseException) -> str:
    return ' '.join(str(e).split()) or type(e).__name__
