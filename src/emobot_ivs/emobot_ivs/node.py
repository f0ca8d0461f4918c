"""ivs_node: the virtual sensors in, the internal values out (tick protocol step 3).

On each `virtual/state` it steps the IVS by Δt = this stamp − the previous stamp
and publishes `ivs/state` (emobot_interfaces/InternalValues) stamped like its
input, exactly one per input, and `ivs/<name>` (Float32) for each value that has
a subscriber (plots, the recorder). A repeated stamp gets the same values again
from the TickStage, without a second step.
"""
from rclpy.node import Node
from std_msgs.msg import Float32

from emobot_common.contract import TOPIC_IVS_STATE, TOPIC_VIRTUAL_STATE, ivs_topic
from emobot_common.ros.convert import internal_values_msg, stamp_to_sec
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import declare_parameters
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.spin import main_for
from emobot_common.tick_protocol import TickStage
from emobot_interfaces.msg import InternalValues, VirtualSensors

from emobot_ivs.ivs import InternalValueSystem, TickIntegrator
from emobot_ivs.parameters import PARAMETERS
from emobot_ivs.value_sets import Inputs


class IvsNode(LeanEntities, Node):
    def __init__(self, **node_options):
        super().__init__('ivs', **node_options)
        params = declare_parameters(self, PARAMETERS)
        self._ivs = TickIntegrator(InternalValueSystem(params))
        self._value_set = params['value_set']
        self._names = self._ivs.ivs.names
        self._stage = TickStage(('virtual',))
        self._value_pubs = [self.create_publisher(Float32, ivs_topic(name), PIPELINE)
                            for name in self._names]
        self._state_pub = self.create_publisher(InternalValues, TOPIC_IVS_STATE, PIPELINE)
        self._sub = self.create_subscription(VirtualSensors, TOPIC_VIRTUAL_STATE, self._on_virtual,
                                             PIPELINE)
        self.get_logger().info(f"value set {params['value_set']!r}: {', '.join(self._names)}")

    def _step(self, stamp, inputs):
        msg = inputs['virtual']
        values, status = self._ivs.on_input(
            stamp, Inputs(msg.active, msg.food, msg.home, msg.distraction))
        if status == 'stale':
            self.get_logger().warning(
                f'{TOPIC_VIRTUAL_STATE} stamp {stamp:.3f} is older than the last one: '
                'values re-published without a step', throttle_duration_sec=5.0)
        return values

    def _on_virtual(self, msg):
        stamp = stamp_to_sec(msg.header.stamp)
        values = self._stage.offer('virtual', stamp, msg, self._step).value
        self._state_pub.publish(internal_values_msg(stamp, self._value_set, self._names, values))
        for pub, value in zip(self._value_pubs, values):
            if pub.get_subscription_count():
                pub.publish(Float32(data=float(value)))


main = main_for(IvsNode)
