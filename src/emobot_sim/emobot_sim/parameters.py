"""The parameters of sim_node (docs/sim.md), as plain data.

Kept out of node.py so that the runner (emobot_bringup) can check the options it
turns into these parameters (--speed, --duration, --seed) against the same
ranges before it starts any node.
"""
from emobot_common import contract
from emobot_common.param_spec import ParamSpec
from emobot_common.robot_model import ROBOT_PARAM

PARAMS = (
    ROBOT_PARAM,
    ParamSpec('world', 'default',
              "world: a shipped name ('default', 'open_room') or a path to a YAML file",
              read_only=True),
    ParamSpec('seed', 0, 'seed of every noise generator: the same seed gives the same run', min=0,
              max=contract.SEED_MAX, read_only=True),
    ParamSpec('physics_rate', 100.0,
              'physics steps per simulated second (a multiple of sensor_rate)', min=1.0,
              max=10000.0, read_only=True),
    ParamSpec('sensor_rate', 20.0,
              'control ticks per simulated second: sensors, /clock, one cmd_vel each', min=0.1,
              max=1000.0, read_only=True),
    ParamSpec('speed', 1.0, 'real-time factor when not in lockstep (1.0 = real time)', min=0.001,
              max=100000.0, read_only=True),
    ParamSpec('lockstep', False,
              'advance one tick only after the cmd_vel answering the last one (--speed max)',
              read_only=True),
    ParamSpec('lockstep_timeout', 1.0,
              'wall seconds to wait for an answer before publishing the tick again', min=0.01,
              max=3600.0, read_only=True),
    ParamSpec('start_delay', 3.0,
              'lockstep: wall seconds the graph must be still (no new publisher or subscriber) '
              'before the first tick', min=0.0, max=60.0, read_only=True),
    ParamSpec('wait_for_nodes', '',
              'lockstep: comma-separated names of nodes that must subscribe to one of the '
              "tick's topics (/clock, sensors/frame, ir/range_00, virtual/state, ivs/state) "
              'before the first tick (the runner lists the rest of its graph, recorder '
              'included)', read_only=True),
    ParamSpec('end_time', 0.0,
              'simulated seconds after which the node shuts down cleanly (0 = run forever)',
              min=0.0, read_only=True),
    ParamSpec('cmd_timeout', 0.5,
              'simulated seconds without a valid cmd_vel before the robot stops', min=0.001,
              max=3600.0, read_only=True),
    ParamSpec('stamped', True,
              'subscribe cmd_vel as TwistStamped, whose stamp names the tick it answers '
              '(lockstep needs it); false: plain Twist, for third-party tools at real time',
              read_only=True),
    ParamSpec('max_recorder_lag', 0,
              'lockstep: ticks the simulator may run ahead of the last /clock the recorder '
              'reports written on recorder/progress (0 = no pacing; the runner sets it when '
              'it records)', min=0, max=1_000_000, read_only=True),
    ParamSpec('recorder_timeout', contract.RECORDER_TIMEOUT,
              'lockstep pacing: wall seconds without news from the recorder after which the '
              'simulator goes on without pacing (warns once)', min=0.01, max=3600.0,
              read_only=True),
    ParamSpec('marker_rate', 5.0,
              'arena/markers per simulated second (0 = only at start and when a wall moves)',
              min=0.0, max=100.0, read_only=True),
)


def spec(name: str) -> ParamSpec:
    return next(p for p in PARAMS if p.name == name)
