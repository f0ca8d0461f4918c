"""The names every part of the EMOBOT graph agrees on.

One place for topic names, frames, the order of the internal values and the
canonical behaviour ids, so that the nodes, the experiments and the tests cannot
drift apart. docs/interfaces.md explains each of them; this module holds no logic.
"""

NUM_IR = 18
"""Infrared distance sensors around the body of the EMOBOT robot (paper §6.2, Fig. 8); a
robot description may have fewer (the five-sensor robot of the real-valued simulation,
Fig. 7), never more."""

ROBOTS = ('emobot', 'five_sensor')
"""The robot descriptions shipped in emobot_common (emobot_common.robot_model.load_robot by
name): the six-wheel EMOBOT robot with 18 rangers, and the five-ranger robot of the
real-valued simulation."""

IR_MIN_RANGE = 0.10
IR_MAX_RANGE = 0.80
"""Reliable range of the infrared rangers in metres (paper §6.2)."""

# --- frames (REP 103 / REP 105) -------------------------------------------------
FRAME_WORLD = 'world'        # fixed frame of the arena (ground truth, markers)
FRAME_ODOM = 'odom'
FRAME_BASE = 'base_link'
FRAME_LIGHT_RIGHT = 'light_right_link'
FRAME_LIGHT_CEILING = 'light_ceiling_link'


def ir_frame(index: int) -> str:
    return f'ir_{index:02d}_link'


# --- topics (relative names, so a namespace can hold a second robot) ------------
TOPIC_CLOCK = '/clock'
TOPIC_CMD_VEL = 'cmd_vel'
# TwistStamped from a human (teleop_keyboard); overrides the bank
TOPIC_TELEOP_CMD_VEL = 'teleop/cmd_vel'
TOPIC_ODOM = 'odom'
TOPIC_GROUND_TRUTH = 'ground_truth/odom'
TOPIC_CONTACTS = 'contacts'  # emobot_interfaces/Contacts: count (cumulative), in_contact
TOPIC_LIGHT_RIGHT = 'light/right'
TOPIC_LIGHT_CEILING = 'light/ceiling'
TOPIC_MARKERS = 'arena/markers'
TOPIC_RECORDER_PROGRESS = 'recorder/progress'
"""rosgraph_msgs/Clock: the stamp of the last /clock message the recorder has written, at most
once per tick. A lockstep simulator with max_recorder_lag > 0 does not step more than that many
ticks past it (docs/interfaces.md, 'Pacing by the recorder')."""
SEED_MAX = 2**31 - 1
"""The largest seed every node that draws random numbers takes
(the runner's --seed is given to all)."""
RECORDER_MAX_LAG = 100
"""Ticks a lockstep simulator may run ahead of its recorder when the runner records: 5 s of
simulated time at 20 Hz, a tenth of the recorder's reader history (emobot_bag QUEUE_DEPTH)."""
RECORDER_TIMEOUT = 10.0
"""Wall seconds a paced simulator waits for news from its recorder before it gives up pacing."""


def ir_topic(index: int) -> str:
    return f'ir/range_{index:02d}'


TOPIC_SENSOR_FRAME = 'sensors/frame'
"""All raw sensors of one tick in one emobot_interfaces/SensorFrame, stamped t_k like the
standard topics above, which stay for RViz, bags and third-party tools. The controller nodes
take this one message a tick instead of 21 (docs/interfaces.md, 'The sensor frame')."""
SENSOR_INPUTS = ('frame', 'topics')
"""Values of a controller node's `sensor_input` parameter:
the bundle, or the 21 standard topics."""


VIRTUAL_SENSORS = ('active', 'food', 'home', 'distraction')
"""Binary virtual sensors, published on ``virtual/<name>`` (std_msgs/Bool) and
their continuous levels on ``virtual/<name>_level`` (std_msgs/Float32)."""
TOPIC_VIRTUAL_STATE = 'virtual/state'


def virtual_topic(name: str) -> str:
    return f'virtual/{name}'


def virtual_level_topic(name: str) -> str:
    return f'virtual/{name}_level'


DRIVES = ('fatigue', 'hunger', 'homesickness', 'curiosity')
EMOTIONS = ('fear', 'anger', 'boredom', 'happiness')
INTERNAL_VALUES = DRIVES + EMOTIONS
"""The order of the IVS snapshot (paper §4.2-4.3)."""
SIM62_VALUES = ('boredom', 'curiosity', 'home_sweet_home', 'joy', 'tiredness')
"""The internal values of the real-valued simulation (paper §6.2),
in snapshot order (docs/ivs.md)."""
VALUE_SET_NAMES = {'emobot': INTERNAL_VALUES, 'sim62': SIM62_VALUES}
"""The IVS's value sets (its `value_set` parameter) and the names each publishes on ivs/state."""
ALL_INTERNAL_VALUES = tuple(dict.fromkeys(INTERNAL_VALUES + SIM62_VALUES))
"""Every name an internal value can have, whatever the set: what the selector's axes may be."""
TOPIC_IVS_STATE = 'ivs/state'


def ivs_topic(name: str) -> str:
    return f'ivs/{name}'


TOPIC_BEHAVIOUR = 'behaviour'              # selected id, latched
TOPIC_SELECTION = 'selection'              # per-tick weights over the bank
TOPIC_BEHAVIOUR_STATUS = 'behaviour/status'
TOPIC_REWARD = 'reward'
TOPIC_SELECTOR_BOX = 'selector/box'               # std_msgs/String, e.g. 'fatigue=H,hunger=vL,...'
TOPIC_SELECTOR_MATRIX = 'selector/matrix'         # Float32MultiArray [box, behaviour], low rate
# String (JSON: axes, levels, behaviours), latched
TOPIC_SELECTOR_MATRIX_INFO = 'selector/matrix_info'
LEVELS = ('vL', 'L', 'H', 'vH')
"""Quantisation levels of an internal value (paper-readings §3)."""

# --- the bank of behaviour primitives (paper §6.2) ------------------------------
LOW_LEVEL = ('forward', 'backward', 'turn_left', 'turn_right', 'curve_left', 'curve_right',
             'sit_and_rest')
MID_LEVEL_1 = ('wall_follow_left', 'wall_follow_right', 'braitenberg_3b', 'position_at_object')
MID_LEVEL_2 = ('random_move', 'escape', 'search_passage', 'round_trip', 'orbit')
CANONICAL_BEHAVIOURS = LOW_LEVEL + MID_LEVEL_1 + MID_LEVEL_2
"""Canonical behaviour ids."""
VARIANTS = ('turn_left_20', 'turn_right_20', 'forward_4', 'step_back', 'side_step_right',
            'search_exit', 'search_object', 'wander')
"""The further primitives of the §6.2 list that are not one of the canonical ones (random walk,
escape, sit and rest and Braitenberg 3b are), parameterised steps of the bank."""
BEHAVIOURS = CANONICAL_BEHAVIOURS + VARIANTS
"""Every id of the bank (of a robot that has every sector of rangers):
what a selector may choose."""
SIM62_BEHAVIOURS = ('sit_and_rest', 'turn_left_20', 'forward_4', 'escape', 'step_back',
                    'search_exit', 'random_move', 'side_step_right', 'turn_right_20',
                    'search_object', 'wander', 'braitenberg_3b')
"""The 12 primitives of the real-valued simulation, in the paper's order (§6.2)."""
CONTROLLERS = ('switch_before', 'switch_after', 'mix')
"""How the bank turns a selection into one command (paper §5.2): the behaviours' and the
selector's `controller` parameter; with 'mix' the selector's `selection` carries graded
weights, not one-hot ones."""

NOMINAL_SPEED = 0.2                 # m/s (paper §6.2)
NOMINAL_TURN_RATE_DEG = 96.0        # deg/s (paper §6.2)
