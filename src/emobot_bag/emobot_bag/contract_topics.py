"""The topics of an EMOBOT run and their types, so the recorder can subscribe before discovery.

At ``--speed max`` the simulator runs dozens of ticks in the half second graph
discovery needs to report its publishers; a recorder that only subscribed to
what it had discovered would miss the start of every run. Subscribing to these
names at start-up (types from docs/interfaces.md) closes that gap; discovery then
corrects type or QoS where a publisher differs (e.g. cmd_vel as plain Twist).
"""
from emobot_common import contract as c

LATCHED = frozenset((c.TOPIC_BEHAVIOUR, c.TOPIC_SELECTOR_MATRIX_INFO, c.TOPIC_MARKERS))
PER_NODE = frozenset(('/parameter_events', '/rosout'))
"""Topics every node publishes on: a message can come from a node the recorder has not
discovered yet, so a gap in their sequence numbers says nothing (tally.py counts gaps only
on single-publisher topics; seen: 8 false drops on /parameter_events in a 10-minute run)."""


def run_topics() -> dict:
    """{relative or absolute name: ROS type name} of everything a simulated run publishes."""
    topics = {c.ir_topic(i): 'sensor_msgs/msg/Range' for i in range(c.NUM_IR)}
    topics.update({
        c.TOPIC_CLOCK: 'rosgraph_msgs/msg/Clock',
        c.TOPIC_SENSOR_FRAME: 'emobot_interfaces/msg/SensorFrame',
        c.TOPIC_LIGHT_RIGHT: 'sensor_msgs/msg/Illuminance',
        c.TOPIC_LIGHT_CEILING: 'sensor_msgs/msg/Illuminance',
        c.TOPIC_ODOM: 'nav_msgs/msg/Odometry',
        c.TOPIC_GROUND_TRUTH: 'nav_msgs/msg/Odometry',
        c.TOPIC_CONTACTS: 'emobot_interfaces/msg/Contacts',
        c.TOPIC_MARKERS: 'visualization_msgs/msg/MarkerArray',
        c.TOPIC_CMD_VEL: 'geometry_msgs/msg/TwistStamped',
        c.TOPIC_VIRTUAL_STATE: 'emobot_interfaces/msg/VirtualSensors',
        c.TOPIC_IVS_STATE: 'emobot_interfaces/msg/InternalValues',
        c.TOPIC_SELECTION: 'emobot_interfaces/msg/Selection',
        c.TOPIC_BEHAVIOUR: 'std_msgs/msg/String',
        c.TOPIC_BEHAVIOUR_STATUS: 'std_msgs/msg/String',
        c.TOPIC_REWARD: 'std_msgs/msg/Float32',
        c.TOPIC_SELECTOR_BOX: 'std_msgs/msg/String',
        c.TOPIC_SELECTOR_MATRIX: 'std_msgs/msg/Float32MultiArray',
        c.TOPIC_SELECTOR_MATRIX_INFO: 'std_msgs/msg/String',
    })
    for name in c.VIRTUAL_SENSORS:
        topics[c.virtual_topic(name)] = 'std_msgs/msg/Bool'
        topics[c.virtual_level_topic(name)] = 'std_msgs/msg/Float32'
    for name in c.INTERNAL_VALUES:
        topics[c.ivs_topic(name)] = 'std_msgs/msg/Float32'
    return topics


def initial_qos(name: str) -> dict:
    """What to subscribe with before any publisher is known: the contract's choice
    (qos.py there)."""
    return {'reliability': 'reliable',
            'durability': 'transient_local' if name in LATCHED else 'volatile'}
