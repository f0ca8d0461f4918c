"""compose: every node of a run as an rclpy node of one process, on one executor
(`scripts/emobot run --compose`).

This module is the plain part (which classes, which arguments, the order of the stop);
compose_node.py builds and spins the nodes.

The ROS 2 composition pattern (ros2/demos `composition`, rclcpp's component
container) for Python: rclpy has no component container, so this module imports
the node class behind each package's executable (NODE_CLASSES) and spins the
instances together. Each node is built with the very arguments its own process
would get (graph.ros_args: the run's per-node parameters, then `--params-file`),
as its `cli_args`, with the global arguments off, so names, topics, parameters,
QoS and the tick protocol are those of the separate processes; only the
messages between the nodes no longer leave the process.

Which executor, by measurement (docs/benchmarks.md, 'The graph composed in one
process'): rclpy's EventsExecutor (`rclpy.experimental`, in C++: it keeps its
wait set instead of rebuilding it from every entity of every node on each wait,
which is most of a SingleThreadedExecutor's time with the parameter services of
six nodes in it) was about 1.5-2x as fast as the SingleThreadedExecutor, and a
MultiThreadedExecutor with a thread per node 2-4x slower than that: the nodes'
Python callbacks take the GIL in turn, and the threads add their hand-overs. The
EventsExecutor of rclpy 7.1 (Jazzy) has no guard conditions (the nodes here use
none in one process, NODE_OPTIONS) and fails on a subscription whose callback
takes the MessageInfo ("SystemError: null argument to internal routine"). So on
the EventsExecutor (the default) the recorder takes its messages without it
(RecorderNode message_info=False): its tally cannot count gaps in the publishers'
sequence numbers, and a message's publish time in the bag is its receive time;
a lost message still shows as a missing tick stamp. `--executor single` keeps
the recorder's MessageInfo, at about half the speed; `multi` is for measuring.

The process stops, in the order the runner stops separate processes
(run.STOP_ORDER):

- when the simulator reaches `end_time` (it calls SimNode.end_run, which here
  asks for the stop instead of shutting the context down), or on SIGINT or
  SIGTERM (the runner's stop, or its lifeline); a second signal shuts down at once;
- the sensor source is destroyed first; the others get SETTLE wall seconds to
  answer the tick in flight; then each node of the pipeline is closed and
  destroyed; last the recorder takes what is still queued and closes its bag
  (RecorderNode.request_stop), which shuts the context down.

A node that cannot be built (a bad parameter) stops the process with exit code
1 and a line naming it, as its own process would; the optional Foxglove view is
left out instead (run.OPTIONAL_NODES). An exception in a callback is printed with
its traceback, the bag is still closed, and the exit code is 1.
"""
import argparse
import json

from emobot_bringup.graph import ros_args

NODE_CLASSES = {
    ('emobot_bag', 'recorder_node'): 'emobot_bag.node:RecorderNode',
    ('emobot_behaviours', 'behaviour_node'): 'emobot_behaviours.node:BehaviourNode',
    ('emobot_selector', 'selector_node'): 'emobot_selector.node:SelectorNode',
    ('emobot_ivs', 'ivs_node'): 'emobot_ivs.node:IvsNode',
    ('emobot_sensors', 'virtual_sensors_node'): 'emobot_sensors.node:VirtualSensorsNode',
    ('emobot_sim', 'sim_node'): 'emobot_sim.node:SimNode',
    ('emobot_driver', 'driver_node'): 'emobot_driver.node:DriverNode',
    ('emobot_bringup', 'foxglove_node'): 'emobot_bringup.foxglove_node:FoxgloveBridge',
}
"""The class each executable of the graph runs (its console script is main_for(class))."""

NODE_OPTIONS = {'recorder': {'handle_signals': False}, 'foxglove_bridge': {'request_poll': 0.05},
                'driver': {'data_poll': 0.002}}
"""What a node does differently in one process: the recorder leaves the signals to the
composition, which stops it last (request_stop); as the EventsExecutor has no guard conditions,
the Foxglove view looks for its server's requests on a timer, and the driver for the bytes its
reading thread has received every 2 ms (a board frame waits at most that long; about 1 % of a
core)."""
RECORDER_FOR_EVENTS = {'message_info': False}
"""The recorder on the EventsExecutor: no MessageInfo (see the module)."""
SOURCES = ('sim', 'driver')
STOP_ORDER = ('sim', 'driver', 'virtual_sensors', 'ivs', 'selector', 'behaviours')
"""run.STOP_ORDER without the recorder, which stops last, after a drain."""
OPTIONAL = ('foxglove_bridge',)
SETTLE = 0.2
"""Wall seconds the graph gets, after the source is gone, to answer the tick in flight (as the
simulator waits before its end_time shutdown)."""
POLL = 0.1
"""Longest wait of the executor, so that a stop request is seen while nothing happens."""
EXECUTORS = ('events', 'single', 'multi')


def composed_arguments(nodes, params_file=None, executor: str = 'events') -> list:
    """The command-line arguments of `compose` for the graph's NodeSpecs (graph.build_graph)."""
    for spec in nodes:
        if (spec.package, spec.executable) not in NODE_CLASSES:
            raise ValueError(
                f'--compose: no node class known for {spec.package} {spec.executable}')
    specs = [{'name': spec.name, 'package': spec.package, 'executable': spec.executable,
              'args': ros_args(spec, params_file)} for spec in nodes]
    return ['--executor', executor, json.dumps(specs)]


def parse_args(argv):
    parser = argparse.ArgumentParser(prog='compose', description=__doc__.split('\n\n')[0])
    parser.add_argument('--executor', choices=EXECUTORS, default='events',
                        help="rclpy's EventsExecutor (default), SingleThreadedExecutor, or "
                             'MultiThreadedExecutor with a thread per node')
    parser.add_argument('graph',
                        help='JSON list of {name, package, executable, args} (composed_arguments)')
    args = parser.parse_args(argv)
    try:
        args.specs = json.loads(args.graph)
        for spec in args.specs:
            if (spec['package'], spec['executable']) not in NODE_CLASSES:
                parser.error(f'no node class known for {spec["package"]} {spec["executable"]}')
    except (ValueError, KeyError, TypeError) as exc:
        parser.error(f'graph: {exc}')
    return args
