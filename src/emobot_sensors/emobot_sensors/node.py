"""virtual_sensors_node: raw sensor ticks in, the four virtual sensors out (tick protocol step 2).

On each complete SensorFrame it publishes the `virtual/state` snapshot for the frame's
stamp, and `virtual/<name>` (Bool) and `virtual/<name>_level` (Float32) to those that
have a subscriber (plots, the recorder: eight messages a tick no node reads). A frame
whose stamp was already processed (the simulator re-publishing a tick) gets the cached
answer again; the window and the hysteresis are not advanced twice.
"""
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float32

from emobot_common.contract import TOPIC_VIRTUAL_STATE, VIRTUAL_SENSORS, virtual_level_topic, virtual_topic
from emobot_common.ros.convert import named_values_msg
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.sensors import SENSOR_INPUT_PARAM, SensorSubscriber
from emobot_common.ros.spin import main_for
from emobot_sensors.parameters import PARAMETERS
from emobot_common.tick_cache import TickCache
from emobot_sensors.virtual_sensors import SNAPSHOT_NAMES, VirtualSensors


class VirtualSensorsNode(LeanEntities, Node):
    def __init__(self):
        super().__init__('virtual_sensors')
        params = declare_parameters(self, [ParamSpec(**entry, read_only=True) for entry in PARAMETERS]
                                    + [SENSOR_INPUT_PARAM])
        self._core = VirtualSensors(params)
        self._cache = TickCache()
        self._bool_pubs = {name: self.create_publisher(Bool, virtual_topic(name), PIPELINE)
                           for name in VIRTUAL_SENSORS}
        self._level_pubs = {name: self.create_publisher(Float32, virtual_level_topic(name), PIPELINE)
                            for name in VIRTUAL_SENSORS}
        self._state_pub = self.create_publisher(JointState, TOPIC_VIRTUAL_STATE, PIPELINE)
        self._sensors = SensorSubscriber(self, self._on_frame, source=params['sensor_input'])

    def _on_frame(self, frame):
        reading = self._cache.get(frame.stamp)
        if reading is None:
            reading = self._core.update(frame)
            self._cache.put(frame.stamp, reading)
        self._state_pub.publish(named_values_msg(frame.stamp, SNAPSHOT_NAMES, reading.snapshot()))
        for name in VIRTUAL_SENSORS:
            if self._bool_pubs[name].get_subscription_count():
                self._bool_pubs[name].publish(Bool(data=getattr(reading, name)))
            if self._level_pubs[name].get_subscription_count():
                self._level_pubs[name].publish(Float32(data=getattr(reading, name + '_level')))


main = main_for(VirtualSensorsNode)
