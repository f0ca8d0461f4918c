"""virtual_sensors_node: raw sensor ticks in, the four virtual sensors out (tick protocol step 2).

On each complete SensorFrame it publishes `virtual/state` (emobot_interfaces/VirtualSensors)
for the frame's stamp, and `virtual/<name>` (Bool) and `virtual/<name>_level` (Float32) to
those that have a subscriber (plots, the recorder: eight messages a tick no node reads). A
frame whose stamp was already processed (the simulator re-publishing a tick) gets the same
answer again from the TickStage; the memory, the habituation and the
hysteresis are not advanced twice.
"""
from rclpy.node import Node
from std_msgs.msg import Bool, Float32

from emobot_common.contract import (
    TOPIC_VIRTUAL_STATE,
    VIRTUAL_SENSORS,
    virtual_level_topic,
    virtual_topic,
)
from emobot_common.ros.convert import virtual_sensors_msg
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import declare_parameters
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.sensors import SENSOR_INPUT_PARAM, SensorSubscriber
from emobot_common.ros.spin import main_for
from emobot_common.tick_protocol import TickStage
from emobot_interfaces.msg import VirtualSensors

from emobot_sensors.parameters import PARAMETERS
from emobot_sensors.virtual_sensors import VirtualSensors as VirtualSensorsCore


class VirtualSensorsNode(LeanEntities, Node):
    def __init__(self, **node_options):
        super().__init__('virtual_sensors', **node_options)
        params = declare_parameters(self, [*PARAMETERS, SENSOR_INPUT_PARAM])
        self._core = VirtualSensorsCore({spec.name: params[spec.name] for spec in PARAMETERS})
        self._stage = TickStage(('frame',))
        self._bool_pubs = {name: self.create_publisher(Bool, virtual_topic(name), PIPELINE)
                           for name in VIRTUAL_SENSORS}
        self._level_pubs = {
            name: self.create_publisher(Float32, virtual_level_topic(name), PIPELINE)
            for name in VIRTUAL_SENSORS}
        self._state_pub = self.create_publisher(VirtualSensors, TOPIC_VIRTUAL_STATE, PIPELINE)
        self._sensors = SensorSubscriber(self, self._on_frame, source=params['sensor_input'])

    def _on_frame(self, frame):
        answer = self._stage.offer('frame', frame.stamp, frame,
                                   lambda _stamp, inputs: self._core.update(inputs['frame']))
        reading = answer.value
        self._state_pub.publish(virtual_sensors_msg(frame.stamp, vars(reading)))
        for name in VIRTUAL_SENSORS:
            if self._bool_pubs[name].get_subscription_count():
                self._bool_pubs[name].publish(Bool(data=getattr(reading, name)))
            if self._level_pubs[name].get_subscription_count():
                self._level_pubs[name].publish(Float32(data=getattr(reading, name + '_level')))


main = main_for(VirtualSensorsNode)
