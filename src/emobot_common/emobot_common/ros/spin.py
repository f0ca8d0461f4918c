"""A node's main(): init, spin, and a clean shutdown on SIGINT.

Follows ros2/examples: Ctrl-C (KeyboardInterrupt) and an external shutdown end
the spin quietly with exit code 0. What goes wrong while the node is being built
(a bad parameter, a malformed file, a parameter given that the node does not
have) is printed as one line naming what is wrong and ends the process with exit
code 1, instead of a traceback. An exception from a callback while the node runs
is a bug: it is printed with its traceback and ends the process with exit code 1.

Under the runner the node also watches the runner's process (emobot_common.lifeline)
and stops as on SIGINT when the runner is gone.
"""
import os
import sys
import traceback

import rclpy
from rclpy.executors import ExternalShutdownException

from emobot_common import lifeline, param_files


class StartupError(Exception):
    """Raised by a node's constructor for bad configuration; printed without a traceback."""


MAX_FAILED_TAKES = 10
"""Failed takes in a row after which the node gives up (one is dropped with an error)."""


def _is_failed_take(exc: BaseException) -> bool:
    """True for rclpy failing to take a message (inside the executor, before any callback ran).

    Seen rarely under load: `take_message` raising RuntimeError ("Unable to convert
    call argument '0' to Python object"). Its innermost Python frame is the
    executor's take; an error raised by a callback has the callback's frames below.
    """
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return False
    last = frames[-1]
    return last.name.startswith('_take_') and f'{os.sep}rclpy{os.sep}' in last.filename


def spin_until(executor, logger, done=None, timeout_sec=None) -> None:
    """executor.spin_once() until its context is shut down (or `done()` is true), except that a
    message rclpy fails to take is dropped with an error, not fatal.

    One bad message must not stop the graph; MAX_FAILED_TAKES in a row still do.
    Any other exception ends the spin. `timeout_sec` bounds each wait, so that `done`
    is looked at even when nothing happens.
    """
    failed_in_a_row = 0
    while executor.context.ok() and not (done is not None and done()):
        try:
            executor.spin_once(timeout_sec=timeout_sec)
            failed_in_a_row = 0
        except RuntimeError as exc:
            if not _is_failed_take(exc):
                raise
            failed_in_a_row += 1
            logger.error(
                f'dropped a message rclpy could not take ({failed_in_a_row} in a row): {exc}')
            if failed_in_a_row >= MAX_FAILED_TAKES:
                raise


def _spin(node) -> None:
    """rclpy.spin of one node, through spin_until."""
    executor = rclpy.get_global_executor()
    executor.add_node(node)
    try:
        spin_until(executor, node.get_logger())
    finally:
        executor.remove_node(node)


def check_parameter_overrides(node, argv) -> None:
    """Refuse a parameter given to the node by name that it does not declare (param_files)."""
    sections = []
    for path in param_files.files_in_arguments(argv):
        sections += param_files.load(path)
    overrides = getattr(node, '_parameter_overrides', {})
    declared = [name for name in overrides if node.has_parameter(name)]
    refused, ignored = param_files.unknown_overrides(node.get_fully_qualified_name(), overrides,
                                                     declared, sections)
    for name, where in ignored:
        node.get_logger().info(
            f'parameter {name!r} ({where}) is not a parameter of this node: not used here')
    if refused:
        names = sorted(node._parameters)
        text = '; '.join(f'{name!r} from {where}' for name, where in refused)
        raise StartupError(f'node {node.get_name()!r} has no parameter {text} (a misspelling?); '
                           f'its parameters are: {", ".join(names)}')


def run_node(node_class, args=None) -> int:
    argv = sys.argv if args is None else args
    name = os.path.basename(argv[0] if argv else '') or node_class.__name__

    def say(text):
        print(f'[{node.get_name() if node is not None else name}] {text}', file=sys.stderr,
              flush=True)

    node = None
    try:
        watch = lifeline.watch_runner(name)
    except ValueError as exc:
        say(f'error: {exc}')
        return 1
    rclpy.init(args=args)
    code = 0
    try:
        try:
            node = node_class()
            check_parameter_overrides(node, argv)
        except (StartupError, ValueError, OSError) as exc:
            say(f'error: {exc}')
            code = 1
        else:
            if watch is not None:
                watch.arm()
            _spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:       # noqa: BLE001 - a bug in a callback: the traceback says where
        if node is not None and not node.context.ok():
            # SIGINT shut the context down while the executor or a callback was using it (a
            # publish, a wait set): rclpy raises RCLError then. That is the stop asked for.
            pass
        else:
            traceback.print_exc()
            code = 1
    finally:
        if node is not None:
            closer = getattr(node, 'close', None)
            try:
                if closer is not None:
                    closer()
            except (ValueError, OSError) as exc:  # e.g. a bag that cannot be finished: disk full
                say(f'error: {exc}')
                code = 1
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def main_for(node_class):
    """Build a console-script entry point for a node class."""
    def main(args=None):
        sys.exit(run_node(node_class, args))
    return main
