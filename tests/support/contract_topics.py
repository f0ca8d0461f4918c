"""The contract's topics (docs/interfaces.md) with their types, for tests that listen to a run."""
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Illuminance, Range
from std_msgs.msg import Bool, Float32, Float32MultiArray, String
from visualization_msgs.msg import MarkerArray

from emobot_common import contract as c
from emobot_interfaces.msg import Contacts, InternalValues, Selection, SensorFrame, VirtualSensors


def run_topics(driver: str = 'sim') -> dict:
    """{topic: (type, latched)} that a run publishes on (the human `reward` excepted)."""
    topics = {c.ir_topic(i): (Range, False) for i in range(c.NUM_IR)}
    topics.update({
        c.TOPIC_LIGHT_RIGHT: (Illuminance, False), c.TOPIC_LIGHT_CEILING: (Illuminance, False),
        c.TOPIC_ODOM: (Odometry, False), c.TOPIC_CMD_VEL: (TwistStamped, False),
        c.TOPIC_SENSOR_FRAME: (SensorFrame, False),
        c.TOPIC_VIRTUAL_STATE: (VirtualSensors, False), c.TOPIC_IVS_STATE: (InternalValues, False),
        c.TOPIC_SELECTION: (Selection, False), c.TOPIC_BEHAVIOUR: (String, True),
        c.TOPIC_BEHAVIOUR_STATUS: (String, False), c.TOPIC_SELECTOR_BOX: (String, False),
        c.TOPIC_SELECTOR_MATRIX: (Float32MultiArray, False),
        c.TOPIC_SELECTOR_MATRIX_INFO: (String, True),
    })
    for name in c.VIRTUAL_SENSORS:
        topics[c.virtual_topic(name)] = (Bool, False)
        topics[c.virtual_level_topic(name)] = (Float32, False)
    for name in c.INTERNAL_VALUES:
        topics[c.ivs_topic(name)] = (Float32, False)
    if driver == 'sim':
        topics.update({
            c.TOPIC_CLOCK: (Clock, False), c.TOPIC_GROUND_TRUTH: (Odometry, False),
            c.TOPIC_CONTACTS: (Contacts, False), c.TOPIC_MARKERS: (MarkerArray, True),
        })
    return topics
