"""ivs_node: the virtual sensors in, the internal values out (tick protocol step 3).

On each `virtual/state` it steps the IVS by Δt = this stamp − the previous stamp
and publishes the `ivs/state` snapshot stamped like its input, exactly one per
input, and `ivs/<name>` (Float32) for each value that has a subscriber (plots,
the recorder). A repeated stamp gets the cached values again without a second
step.
"""
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32

from emobot_common.contract import TOPIC_IVS_STATE, TOPIC_VIRTUAL_STATE, VIRTUAL_SENSORS, ivs_topic
from emobot_common.ros.convert import named_values, named_values_msg, stamp_to_sec
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.spin import main_for
from emobot_ivs.ivs import InternalValueSystem, TickIntegrator
from emobot_ivs.parameters import PARAMETERS
from emobot_ivs.value_sets import Inputs


class IvsNode(LeanEntities, Node):
    def __init__(self):
        super().__init__('ivs')
        params = declare_parameters(self, [ParamSpec(**entry, read_only=True) for entry in PARAMETERS])
        self._ivs = TickIntegrator(InternalValueSystem(params))
        self._names = self._ivs.ivs.names
        self._value_pubs = [self.create_publisher(Float32, ivs_topic(name), PIPELINE) for name in self._names]
        self._state_pub = self.create_publisher(JointState, TOPIC_IVS_STATE, PIPELINE)
        self._sub = self.create_subscription(JointState, TOPIC_VIRTUAL_STATE, self._on_virtual, PIPELINE)
        self.get_logger().info(f"value set {params['value_set']!r}: {', '.join(self._names)}")

    def _on_virtual(self, msg):
        sensors = named_values(msg)
        missing = [name for name in VIRTUAL_SENSORS if name not in sensors]
        if missing:
            self.get_logger().error(f'{TOPIC_VIRTUAL_STATE} without {missing}: ignored', throttle_duration_sec=5.0)
            return
        stamp = stamp_to_sec(msg.header.stamp)
        values, status = self._ivs.on_input(stamp, Inputs(*(sensors[name] > 0.5 for name in VIRTUAL_SENSORS)))
        if status == 'stale':
            self.get_logger().warning(f'{TOPIC_VIRTUAL_STATE} stamp {stamp:.3f} is older than the last one: '
                                      'values re-published without a step', throttle_duration_sec=5.0)
        self._state_pub.publish(named_values_msg(stamp, self._names, values))
        for pub, value in zip(self._value_pubs, values):
            if pub.get_subscription_count():
                pub.publish(Float32(data=float(value)))


main = main_for(IvsNode)
