"""A publish the middleware refuses is one lost message, counted and shown, never a dead node
(docs/reliability.md, publish refused)."""

import pytest
import rclpy
from rclpy.impl.implementation_singleton import rclpy_implementation
from std_msgs.msg import Empty

from quad_node_framework.node_support import QuadNode
from quad_runner.graph import domain_lease

pytestmark = pytest.mark.graph


class RefusingPublisher:
    """Stands for a writer whose publish fails, as rclpy reports it (RCLError)."""

    topic_name = '/refused'

    def __init__(self, refusals: int, sink: list | None = None) -> None:
        self.refusals, self.published, self.sink = refusals, 0, sink

    def publish(self, msg) -> None:
        if self.refusals:
            self.refusals -= 1
            raise rclpy_implementation.RCLError('Failed to publish: cannot publish data')
        self.published += 1
        if self.sink is not None:
            self.sink.append(msg)


def test_a_refused_publish_is_counted_logged_and_the_node_goes_on():
    with domain_lease() as dom:
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=dom)
        node = QuadNode('refusing_publisher', context=ctx)
        try:
            pub = RefusingPublisher(refusals=3)
            sent = [node.publish_counted(pub, Empty()) for _ in range(5)]
            assert sent == [False, False, False, True, True]
            assert node.publish_failed == {'/refused': 3} and pub.published == 2
            real = node.create_publisher(Empty, '/accepted', 1)
            assert node.publish_counted(real, Empty()) and '/accepted' not in node.publish_failed
        finally:
            node.destroy_node()
            rclpy.try_shutdown(context=ctx)


def test_refused_publishes_are_on_diagnostics():
    with domain_lease() as dom:
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=dom)
        node = QuadNode('refusing_publisher', context=ctx)
        seen = []
        node._diag_pub = RefusingPublisher(refusals=0, sink=seen)
        try:
            node.publish_counted(RefusingPublisher(refusals=1), Empty())
            node.publish_diagnostics()
            values = {kv.key: kv.value for kv in seen[-1].status[0].values}
            assert values['publish refused on /refused'] == '1'
        finally:
            node.destroy_node()
            rclpy.try_shutdown(context=ctx)
