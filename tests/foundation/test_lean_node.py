"""LeanEntities: publishers and subscriptions without rclpy's default QoS-event handlers.

The executor adds every event handler of a node to the wait set on each wait;
the graph's nodes leave the default ones out (docs/interfaces.md, 'Publishing
only what is read'). An explicit event_callbacks is still honoured.
"""
import rclpy
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from std_msgs.msg import Float32

from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.qos import PIPELINE


class LeanNode(LeanEntities, Node):
    pass


def test_no_default_event_handlers_unless_asked(ros_env):
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(ros_env['ROS_DOMAIN_ID']))
    try:
        plain = Node('plain', context=context)
        lean = LeanNode('lean', context=context)
        assert plain.create_publisher(Float32, 'x', PIPELINE).event_handlers
        assert plain.create_subscription(Float32, 'x', lambda m: None, PIPELINE).event_handlers
        assert lean.create_publisher(Float32, 'x', PIPELINE).event_handlers == []
        assert (lean.create_subscription(Float32, 'x', lambda m: None, PIPELINE).event_handlers
                == [])
        asked = lean.create_publisher(
            Float32, 'y', PIPELINE,
            event_callbacks=PublisherEventCallbacks(incompatible_qos=lambda event: None))
        assert len(asked.event_handlers) >= 1
        # The node's own /parameter_events publisher is made through the same method.
        handlers = sum(
            len(w.event_handlers) for w in lean.publishers if hasattr(w, 'event_handlers'))
        assert handlers == len(asked.event_handlers)
        plain.destroy_node()
        lean.destroy_node()
    finally:
        rclpy.shutdown(context=context)
