"""`scripts/emobot run`: start the EMOBOT graph, one process per node, and supervise it.

A live Foxglove view (foxglove_node.py) and a status line on stdout
(status_node.py) come with it unless turned off. The run ends when the simulated
duration is over (the simulator shuts itself down at `end_time`), when the
wall-clock duration is over (hardware driver),
or on Ctrl-C / SIGTERM / SIGHUP (a closed terminal). Then every node gets
SIGINT, SIGKILL after a grace period. The exit code is 0 for a clean run, 1 when
a node died or had to be killed, and 2 for bad options, which are all checked
before any node starts; each node's output is in <run dir>/logs/<node>.log.
With --compose the nodes are rclpy nodes of one process (compose.py), which the
runner starts, watches and stops as it does a node (logs/compose.log).
"""
import argparse
import datetime
import json
import math
import os
import signal
import socket
import sys
import time

from emobot_common import contract, lifeline, param_files

from emobot_bringup import live_runs, parts
from emobot_bringup.domains import MAX_ID, SAFE_MAX, DomainBusy, DomainLease
from emobot_bringup.foxglove_channels import DEFAULT_ADDRESS, DEFAULT_PORT, LAYOUT, port_problem
from emobot_bringup.graph import RunOptions, build_graph, ros_args
from emobot_bringup.supervisor import Supervisor, command_for

SOURCE_NODES = ('sim', 'driver')
STOP_ORDER = ('sim', 'driver', 'virtual_sensors', 'ivs', 'selector', 'behaviours', 'recorder')
OPTIONAL_NODES = ('foxglove_bridge',)
"""Nodes the run goes on without: when one ends, it is told and the others keep running."""
COMPOSED = 'compose'
"""The one process of a --compose run (its log: logs/compose.log)."""


def parse_args(argv):
    parser = argparse.ArgumentParser(prog='scripts/emobot run',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=None,
                        help='simulated seconds to run (wall seconds with --driver hardware); '
                             'default: until Ctrl-C')
    parser.add_argument('--speed', default='1',
                        help="real-time factor, or 'max' for lockstep (default 1)")
    parser.add_argument('--world', default='default',
                        help="simulator world: a name or a YAML path (default 'default')")
    parser.add_argument('--robot', default=None,
                        help=f"robot description: {', '.join(contract.ROBOTS)} or a YAML path "
                             '(default emobot)')
    parser.add_argument('--value-set', default=None, choices=tuple(contract.VALUE_SET_NAMES),
                        help='internal value set of the IVS, and the selector that goes with it '
                             '(default emobot)')
    parser.add_argument('--seed', type=int, default=0,
                        help='seed of every random generator (default 0)')
    parser.add_argument('--bag', default=None,
                        help='bag directory to record into (default <run dir>/bag)')
    parser.add_argument('--no-record', action='store_true', help='do not start the recorder')
    parser.add_argument('--driver', choices=('sim', 'hardware'), default='sim',
                        help='sensor source (default sim)')
    parser.add_argument('--port', default='/dev/ttyUSB0',
                        help='serial port of the robot with --driver hardware')
    parser.add_argument('--twist', action='store_true',
                        help='cmd_vel as plain geometry_msgs/Twist instead of TwistStamped, for '
                             'third-party tools (real time only: lockstep knows the tick a '
                             'command answers by its stamp)')
    parser.add_argument('--controller', choices=contract.CONTROLLERS, default=None,
                        help='how the behaviours turn the selection into one command (paper '
                             '5.2), given to the behaviours and the selector (default: their '
                             'own, switch_before)')
    parser.add_argument('--params-file', default=None,
                        help='a ROS 2 parameter file passed to every node')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS_DOMAIN_ID (default: a free one, so that two runs never hear '
                             'each other); refused while another run is on it')
    parser.add_argument('--discovery', choices=('localhost', 'subnet'), default='localhost',
                        help="DDS discovery range; 'subnet' opts in to a graph across machines "
                             '(use with --domain-id)')
    parser.add_argument('--run-dir', default=None,
                        help='where logs (and the default bag) go (default runs/<time>)')
    parser.add_argument('--grace', type=float, default=10.0,
                        help='seconds a node gets to stop after SIGINT')
    parser.add_argument('--foxglove-port', type=int, default=DEFAULT_PORT,
                        help='port of the live Foxglove view, ws://localhost:PORT '
                             f'(default {DEFAULT_PORT})')
    parser.add_argument('--no-foxglove', action='store_true', help='no live Foxglove view')
    parser.add_argument('--no-status', action='store_true', help='no status line on stdout')
    parser.add_argument('--nodes', default=None,
                        help='start only these nodes of the graph (comma-separated, e.g. '
                             'sim,virtual_sensors,ivs), the others being started by another run '
                             'on the same --domain-id (two machines: with --discovery subnet); '
                             'every run of a split graph takes the same options')
    parser.add_argument('--compose', action='store_true',
                        help='every node as an rclpy node of one process on one executor (ROS 2 '
                             'composition), instead of a process per node; same nodes, topics '
                             'and parameters')
    args = parser.parse_args(argv)
    args.nodes = (None if args.nodes is None
                  else [name.strip() for name in args.nodes.split(',') if name.strip()])
    args.link_latest = args.run_dir is None  # runs/latest follows the default run directories
    args.run_dir = os.path.abspath(args.run_dir or default_run_dir())
    if not args.no_record:
        args.bag = os.path.abspath(args.bag or os.path.join(args.run_dir, 'bag'))
    try:
        check_options(args)
    except ValueError as exc:
        parser.error(str(exc))
    return args


def _positive_finite(name, value):
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f'{name} must be a finite number > 0, not {value:g}')


def _check_creatable(option, path):
    """A directory that exists and is writable, or that can be made (nothing is made here)."""
    existing = path
    while not os.path.lexists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise ValueError(f'{option}: {path}: cannot create ({existing} is not a directory)')
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f'{option}: {path}: cannot create ({existing} is not writable)')


def check_options(args) -> None:
    """Every option, before any node starts: ValueError naming the option (exit code 2)."""
    _check_creatable('--run-dir', args.run_dir)
    if args.discovery == 'subnet' and args.domain_id is None:
        raise ValueError('--discovery subnet needs an explicit --domain-id')
    if args.domain_id is not None and not 0 <= args.domain_id <= MAX_ID:
        raise ValueError(f'--domain-id must be in 0..{MAX_ID}')
    if args.duration is not None:
        _positive_finite('--duration', args.duration)
    _positive_finite('--grace', args.grace)
    if not 1 <= args.foxglove_port <= 65535:
        raise ValueError(f'--foxglove-port must be in 1..65535, not {args.foxglove_port}')
    if not 0 <= args.seed <= contract.SEED_MAX:
        raise ValueError(f'--seed must be in 0..{contract.SEED_MAX}, not {args.seed}')
    RunOptions(speed=args.speed).speed_factor()
    if args.twist and args.speed == 'max':
        raise ValueError(
            '--twist cannot be used with --speed max: lockstep needs the stamp of cmd_vel')
    if args.driver == 'sim':
        # The simulator's own loading: a missing or malformed world, or a start pose in a wall.
        from emobot_common.robot_model import load_robot

        from emobot_sim.simulator import Simulator
        from emobot_sim.world import load_world
        try:
            robot = load_robot(args.robot)
        except ValueError as exc:
            raise ValueError(f'--robot: {exc}') from None
        try:
            Simulator(load_world(args.world), robot=robot)
        except ValueError as exc:
            raise ValueError(f'--world: {exc}') from None
    if args.params_file is not None:
        nodes = [spec.name for spec in build_graph(RunOptions(driver=args.driver,
                                                               record=not args.no_record))]
        try:
            param_files.check_file(args.params_file, nodes)
        except ValueError as exc:
            raise ValueError(f'--params-file: {exc}') from None
    if args.nodes is not None:
        check_nodes(args)
    if not args.no_record and recording_here(args):
        from emobot_bag.bag import BagError, check_new_bag_dir
        try:
            check_new_bag_dir(args.bag)
        except BagError as exc:
            raise ValueError(f'--bag: {exc}') from None


def graph_names(args) -> list:
    """The names of the nodes a run with these options has
    (the live view counted in unless turned off)."""
    options = RunOptions(driver=args.driver, record=not args.no_record,
                         foxglove_port=None if args.no_foxglove else args.foxglove_port)
    return [spec.name for spec in build_graph(options)]


def check_nodes(args) -> None:
    """--nodes: known names of this graph, at least one, and an explicit domain
    to meet the other part on."""
    valid = graph_names(args)
    unknown = [name for name in args.nodes if name not in valid]
    if unknown or not args.nodes:
        what = f"unknown node(s) {', '.join(unknown)}" if unknown else 'no node named'
        raise ValueError(f"--nodes: {what}; the nodes of this graph are {','.join(valid)}"
                         + (' (with --driver sim)'
                            if args.driver == 'hardware' and 'sim' in unknown else '')
                         + (' (the recorder is off: --no-record)'
                            if 'recorder' in unknown and args.no_record else '')
                         + (' (the view is off: --no-foxglove)'
                            if 'foxglove_bridge' in unknown and args.no_foxglove else ''))
    if args.domain_id is None:
        raise ValueError('--nodes needs an explicit --domain-id: the other part of the graph '
                         'must find this one')


def started_here(args, name: str) -> bool:
    return args.nodes is None or name in args.nodes


def recording_here(args) -> bool:
    return not args.no_record and started_here(args, 'recorder')


def default_run_dir() -> str:
    root = os.environ.get('EMOBOT_ROOT', os.getcwd())
    return os.path.join(root, 'runs', datetime.datetime.now().strftime('%Y%m%d-%H%M%S'))


def foxglove_layout() -> str:
    from ament_index_python.packages import get_package_share_directory
    return os.path.join(get_package_share_directory('emobot_bringup'), 'layouts', LAYOUT)


def report(text: str) -> None:
    try:
        print(f'emobot run: {text}', file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass            # the terminal is gone (SIGHUP): run.json and the logs still tell


class _StopRequest:
    def __init__(self):
        self.signal = None

    def __call__(self, signum, _frame):
        self.signal = signum


def supervise(args, domain_id: int, lease: DomainLease) -> int:
    run_dir = args.run_dir
    log_dir = os.path.join(run_dir, 'logs')
    os.makedirs(log_dir, exist_ok=True)
    if args.link_latest:
        live_runs.link_latest(run_dir)
    bag = None if args.no_record else args.bag
    foxglove_port = None
    if not args.no_foxglove and started_here(args, 'foxglove_bridge'):
        problem = port_problem(DEFAULT_ADDRESS, args.foxglove_port)
        if problem:
            report(problem)
        else:
            foxglove_port = args.foxglove_port
    options = RunOptions(duration=args.duration, speed=args.speed, world=args.world,
                         seed=args.seed, driver=args.driver, port=args.port,
                         record=not args.no_record, bag=bag, stamped=not args.twist,
                         controller=args.controller, foxglove_port=foxglove_port, robot=args.robot,
                         value_set=args.value_set)
    try:
        nodes = [spec for spec in build_graph(options) if started_here(args, spec.name)]
        if args.compose:
            from emobot_bringup.compose import composed_arguments
            commands = [(COMPOSED, command_for('emobot_bringup', 'compose',
                                               composed_arguments(nodes, args.params_file)))]
        else:
            commands = [(spec.name, command_for(spec.package, spec.executable,
                                                ros_args(spec, args.params_file)))
                        for spec in nodes]
    except (ValueError, FileNotFoundError) as exc:
        report(f'error: {exc}')
        return 2
    mine = None
    if args.nodes is not None:
        try:
            mine = parts.announcement(f'{socket.gethostname()}:{os.getpid()}',
                                      [spec.name for spec in nodes], options, args.params_file)
        except OSError as exc:
            report(f'error: --params-file: {exc}')
            return 2

    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = args.discovery.upper()
    env['ROS_LOG_DIR'] = os.path.join(run_dir, 'ros_log')
    env['PYTHONUNBUFFERED'] = '1'
    # Every node stops by itself if this process dies (emobot_common.lifeline).
    env[lifeline.RUNNER_PID_ENV] = str(os.getpid())
    env[lifeline.RUNNER_GRACE_ENV] = f'{args.grace:g}'
    report(f'run directory {run_dir}; ROS_DOMAIN_ID={domain_id} ({args.discovery} discovery)')
    if args.nodes is not None:
        elsewhere = [name for name in graph_names(args) if name not in args.nodes]
        report(f"a part of the graph: {', '.join(args.nodes)}; "
               f"the others ({', '.join(elsewhere) or 'none'}) are to be started by a run with "
               f'the same options and --nodes on ROS_DOMAIN_ID={domain_id}'
               + ('; the simulator waits for them before its first tick'
                  if started_here(args, 'sim') else ''))

    stop = _StopRequest()
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGHUP, stop)
    # The nodes hold the domain's lock too, so it stays claimed until the last of them is gone.
    supervisor = Supervisor(env, log_dir, report, pass_fds=(lease.fileno(),))
    started = time.monotonic()
    died = []
    ended_by = None
    for name, argv in commands:
        supervisor.start(name, argv)
    if foxglove_port is not None:
        report(f'Foxglove view: ws://localhost:{foxglove_port} '
               f'(layout to import: {foxglove_layout()})')
    # The parts of a split graph check that they make one graph (parts.py).
    watch = None
    if mine is not None:
        from emobot_bringup.parts_node import PartsWatch
        watch = PartsWatch(env, mine)
    disagreed = []
    status = None
    if not args.no_status:
        from emobot_bringup.status_node import ConsoleStatus
        status = ConsoleStatus(env, bag if recording_here(args) else None,
                               wall_stamps=args.driver == 'hardware')
    gone = set()            # optional nodes that ended
    while ended_by is None:
        time.sleep(0.1)
        if status is not None:
            status.update(time.monotonic())
        if stop.signal is not None:
            ended_by = signal.Signals(stop.signal).name
            break
        disagreed = watch.check() if watch is not None else []
        if disagreed:
            if status is not None:
                status.end_line()
            report('error: the parts of the graph do not make one graph (each part must be '
                   'given the same options, and the nodes of each part must be its own):\n'
                   + '\n'.join(f'  {problem}' for problem in disagreed))
            ended_by = 'parts disagree'
            break
        if (args.driver == 'hardware' and args.duration
                and time.monotonic() - started >= args.duration):
            ended_by = 'duration'
            break
        exited = supervisor.first_exited(skip=gone)
        if exited is None:
            continue
        if exited.name in OPTIONAL_NODES:
            gone.add(exited)
            if status is not None:
                status.end_line()
            report(f'{exited.name} ended (exit code {exited.returncode}); the run goes on '
                   f'without it; last lines of {exited.log_path}:\n' + exited.log_tail())
        elif (exited.name in SOURCE_NODES + (COMPOSED,) and exited.returncode == 0
              and args.duration is not None):
            ended_by = 'duration'
        else:
            died.append(exited)
            report(f'node {exited.name} died (exit code {exited.returncode}); '
                   f'last lines of {exited.log_path}:\n' + exited.log_tail())
            ended_by = f'death of {exited.name}'
    if status is not None:
        status.close()
    report(f'stopping ({ended_by})')
    supervisor.stop(STOP_ORDER, args.grace)
    if watch is not None:
        watch.close(disagreed=bool(disagreed))

    failed = [p for p in supervisor.processes
              if p in died or p.killed or (p.returncode not in (0, None) and p not in gone)]
    summary = {
        'ended_by': ended_by,
        'domain_id': domain_id,
        'bag': bag if recording_here(args) else None,
        'nodes': {p.name: {'exit_code': p.returncode, 'killed': p.killed, 'log': p.log_path}
                  for p in supervisor.processes},
        'failed': [p.name for p in failed],
    }
    if watch is not None:
        summary['parts'] = {'here': mine['nodes'], 'others': watch.others,
                            'disagreements': disagreed}
    with open(os.path.join(run_dir, 'run.json'), 'w') as stream:
        json.dump(summary, stream, indent=2)
    for process in supervisor.processes:
        state = 'killed' if process.killed else f'exit {process.returncode}'
        report(f'  {process.name:16s} {state:8s} {process.log_path}')
    if bag and recording_here(args):
        report(f'bag: {bag}')
    if failed:
        report('failed: ' + ', '.join(p.name for p in failed))
        return 1
    return 1 if disagreed else 0


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.domain_id is not None and args.domain_id > SAFE_MAX:
        report(f'warning: ROS 2 documents domain ids 0..{SAFE_MAX} as safe on Linux; '
               f'the DDS ports of {args.domain_id} can collide with the ephemeral ports of '
               'other programs')
    # The runs of a split graph share their domain; a whole graph has it to itself.
    lease = DomainLease(args.domain_id, shared=args.nodes is not None)
    try:
        domain_id = lease.__enter__()
    except DomainBusy as exc:
        report(f'error: {exc}')
        return 2
    # Tools started beside the run (scripts/emobot exec) find its domain here.
    live = live_runs.record(domain_id, args.discovery, args.run_dir, nodes=args.nodes)
    try:
        return supervise(args, domain_id, lease)
    finally:
        live_runs.forget(live)
        lease.__exit__(None, None, None)


if __name__ == '__main__':
    sys.exit(main())
