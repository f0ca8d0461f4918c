"""Which nodes make up an EMOBOT run, and the parameters each is started with.

Pure data: the runner turns it into processes, the tests read it to know what
to expect. One NodeSpec per process; every node is an installed executable that
`ros2 run <package> <executable>` would start.
"""
from dataclasses import dataclass, field
import math
from typing import Optional

from emobot_common import contract

from emobot_selector.selector import PRESETS
from emobot_sim.parameters import spec as sim_parameter


@dataclass
class NodeSpec:
    name: str                 # the node's name, also the name of its log file
    package: str
    executable: str
    params: dict = field(default_factory=dict)


@dataclass
class RunOptions:
    duration: Optional[float] = None   # simulated seconds (wall seconds with the hardware driver)
    speed: str = '1'                   # a real-time factor, or 'max' for lockstep
    world: str = 'default'
    seed: int = 0
    driver: str = 'sim'                # 'sim' or 'hardware'
    port: str = '/dev/ttyUSB0'
    record: bool = True
    bag: Optional[str] = None
    stamped: bool = True               # cmd_vel as TwistStamped (False: Twist, real time only)
    # the behaviours' and the selector's controller (contract.CONTROLLERS)
    controller: Optional[str] = None
    foxglove_port: Optional[int] = None    # the live Foxglove view's port (None: no view)
    # robot description (contract.ROBOTS or a path; None: the nodes' own, emobot)
    robot: Optional[str] = None
    # the IVS's value set and its selector (selector PRESETS; None: emobot)
    value_set: Optional[str] = None

    @property
    def lockstep(self) -> bool:
        return self.speed == 'max'

    def speed_factor(self) -> float:
        """The simulator's `speed`; ValueError for a value outside its range
        (sim parameters.py)."""
        if self.lockstep:
            return 1.0
        speed = sim_parameter('speed')
        try:
            factor = float(self.speed)
        except ValueError:
            factor = math.nan
        if not (math.isfinite(factor) and speed.min <= factor <= speed.max):
            raise ValueError("--speed must be 'max' or a real-time factor in "
                             f'{speed.min:g}..{speed.max:g}, not {self.speed!r}')
        return factor


def build_graph(options: RunOptions) -> list:
    """The nodes of one run, in start-up order (the recorder first, the sensor source last)."""
    sim = options.driver == 'sim'
    if options.driver not in ('sim', 'hardware'):
        raise ValueError(f"--driver must be 'sim' or 'hardware', not {options.driver!r}")
    # Simulated time only where a node reads its clock: the recorder (log time) and the
    # behaviour node (its sensor watchdog). virtual_sensors, ivs and the selector take every
    # time from their inputs' stamps; a /clock reader costs each about 0.5 ms of CPU a tick.
    clocked = {'use_sim_time': sim}
    stepped = dict(seed=options.seed, lockstep=options.lockstep and sim)
    if options.controller is not None:
        if options.controller not in contract.CONTROLLERS:
            raise ValueError(f'--controller must be one of {list(contract.CONTROLLERS)}, '
                             f'not {options.controller!r}')
        # For both, behaviours and selector: with mix the selection carries graded weights.
        stepped['controller'] = options.controller
    robot = {} if options.robot is None else {'robot': options.robot}
    ivs, selector = {}, {}
    if options.value_set is not None:
        if options.value_set not in PRESETS:
            raise ValueError(f'--value-set must be one of {list(PRESETS)}, '
                             f'not {options.value_set!r}')
        ivs, selector = {'value_set': options.value_set}, dict(PRESETS[options.value_set])
    nodes = []
    if options.record:
        nodes.append(NodeSpec('recorder', 'emobot_bag', 'recorder_node',
                              dict(clocked, bag=options.bag)))
    nodes += [
        NodeSpec('behaviours', 'emobot_behaviours', 'behaviour_node',
                 dict(clocked, **stepped, stamped=options.stamped, **robot)),
        NodeSpec('selector', 'emobot_selector', 'selector_node', dict(stepped, **selector)),
        NodeSpec('ivs', 'emobot_ivs', 'ivs_node', ivs),
        NodeSpec('virtual_sensors', 'emobot_sensors', 'virtual_sensors_node', {}),
    ]
    if sim:
        # The simulator keeps its own clock (it is the source of /clock),
        # so no use_sim_time for it.
        sim_params = dict(seed=options.seed, lockstep=options.lockstep, world=options.world,
                          speed=options.speed_factor(), stamped=options.stamped, **robot)
        if options.duration is not None:
            sim_params['end_time'] = float(options.duration)
        # At every speed the first tick waits for the rest of the graph, the recorder included,
        # so that the bag and the controller have the run from its first tick.
        sim_params['wait_for_nodes'] = ','.join(node.name for node in nodes)
        if options.lockstep:
            if options.record:
                # A lockstep run has no deadline: the simulator waits for the recorder
                # as for cmd_vel.
                sim_params['max_recorder_lag'] = contract.RECORDER_MAX_LAG
        nodes.append(NodeSpec('sim', 'emobot_sim', 'sim_node', sim_params))
    else:
        nodes.append(NodeSpec('driver', 'emobot_driver', 'driver_node',
                              dict(clocked, port=options.port, stamped=options.stamped,
                                   wait_for_nodes=','.join(node.name for node in nodes))))
    if options.foxglove_port is not None:
        # After the source: the first tick does not wait for a view.
        nodes.append(NodeSpec('foxglove_bridge', 'emobot_bringup', 'foxglove_node',
                              dict(port=options.foxglove_port)))
    return nodes


def ros_args(spec: NodeSpec, params_file: Optional[str] = None) -> list:
    """The --ros-args part of a node's command line."""
    args = ['--ros-args']
    for key, value in spec.params.items():
        if value is None:
            continue
        if isinstance(value, bool):
            text = 'true' if value else 'false'
        elif isinstance(value, (list, tuple)):
            # a string array (YAML flow sequence)
            text = '[' + ','.join(str(item) for item in value) + ']'
        else:
            text = str(value)
        args += ['-p', f'{key}:={text}']
    if params_file:
        args += ['--params-file', params_file]
    return args
