"""A node's main(): init, spin, and a clean shutdown on SIGINT.

Follows ros2/examples: Ctrl-C (KeyboardInterrupt) and an external shutdown end
the spin quietly with exit code 0; an error while building the node (a bad
parameter, a malformed file) is printed as one line naming what is wrong and
ends the process with exit code 1, instead of a traceback.
"""
import os
import sys

import rclpy
from rclpy.executors import ExternalShutdownException


class StartupError(Exception):
    """Raised by a node's constructor for bad configuration; printed without a traceback."""


MAX_FAILED_TAKES = 100


def _spin(node) -> None:
    """rclpy.spin, except that a message rclpy fails to take is dropped with an error, not fatal.

    Seen rarely under load: `take_message` raising RuntimeError ("Unable to convert
    call argument '0' to Python object") inside the executor, which would end the
    node. One bad message must not stop the graph; a run of them still does.
    """
    executor = rclpy.get_global_executor()
    executor.add_node(node)
    failed_in_a_row = 0
    try:
        while rclpy.ok():
            try:
                executor.spin_once()
                failed_in_a_row = 0
            except RuntimeError as exc:
                failed_in_a_row += 1
                node.get_logger().error(f'dropped an event the executor could not handle: {exc}',
                                        throttle_duration_sec=5.0)
                if failed_in_a_row >= MAX_FAILED_TAKES:
                    raise
    finally:
        executor.remove_node(node)


def run_node(node_class, args=None) -> int:
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = node_class()
        _spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (StartupError, ValueError, OSError) as exc:
        name = node.get_name() if node is not None else os.path.basename(sys.argv[0] or node_class.__name__)
        print(f'[{name}] error: {exc}', file=sys.stderr, flush=True)
        code = 1
    finally:
        if node is not None:
            closer = getattr(node, 'close', None)
            if closer is not None:
                closer()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def main_for(node_class):
    """Build a console-script entry point for a node class."""
    def main(args=None):
        sys.exit(run_node(node_class, args))
    return main
