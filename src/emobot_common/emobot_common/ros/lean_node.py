"""Publishers and subscriptions without rclpy's default QoS-event handlers.

rclpy gives every publisher and subscription two event handlers (incompatible
QoS, incompatible type) that only log a warning, and its executor rebuilds the
wait set from every handler of the node on every wait: in the simulator, with 27
publishers, they were most of its per-tick CPU time. Measured on lockstep runs
(docs/benchmarks.md, 'Where a tick of the separate graph goes'): the five
nodes together took about 6.5 ms of CPU a tick with them and 4.5 ms without.

What is lost is rclpy's warning when a peer's QoS or type does not match. The
graph's QoS is fixed in one place (emobot_common.ros.qos) and the sensor
subscriptions are best effort, which matches every publisher; a caller that
wants the warnings passes event_callbacks explicitly.
"""
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks


class LeanEntities:
    """Mixin for a rclpy Node: `class SimNode(LeanEntities, Node)`.

    Node.__init__ creates its /parameter_events publisher, and the time source
    its /clock subscription, through these same methods, so those go lean too.
    """

    def create_publisher(self, *args, **kwargs):
        kwargs.setdefault('event_callbacks', PublisherEventCallbacks(use_default_callbacks=False))
        return super().create_publisher(*args, **kwargs)

    def create_subscription(self, *args, **kwargs):
        kwargs.setdefault('event_callbacks',
                          SubscriptionEventCallbacks(use_default_callbacks=False))
        return super().create_subscription(*args, **kwargs)
