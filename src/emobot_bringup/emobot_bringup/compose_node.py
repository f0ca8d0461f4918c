"""The `compose` executable: builds the nodes of compose.py's graph and spins them
on one executor."""
import importlib
import signal
import sys
import time
import traceback

from emobot_bringup.compose import (
    NODE_CLASSES,
    NODE_OPTIONS,
    OPTIONAL,
    POLL,
    RECORDER_FOR_EVENTS,
    SETTLE,
    SOURCES,
    STOP_ORDER,
    parse_args,
)


def node_class(package: str, executable: str):
    module, _, name = NODE_CLASSES[(package, executable)].partition(':')
    return getattr(importlib.import_module(module), name)


def say(name: str, text: str) -> None:
    try:
        print(f'[{name}] {text}', file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


class _Stop:
    """Why the run stops (None while it runs); set from a signal handler or a callback."""

    def __init__(self, context):
        self.context = context
        self.reason = None

    def request(self, reason: str) -> None:
        if self.reason is None:
            self.reason = reason

    def on_signal(self, signum, _frame):
        if self.reason is not None:         # a second signal: stop at once
            self.context.try_shutdown()
            return
        self.request(signal.Signals(signum).name)


def _build(specs, context, executor_kind, nodes: dict) -> None:
    """Fill `nodes` ({name: node}) in start-up order; StartupError naming the first required node
    that fails (the ones built before it are in `nodes`, to be closed)."""
    from emobot_common.ros.spin import StartupError, check_parameter_overrides
    for spec in specs:
        name, args = spec['name'], list(spec['args'])
        try:
            cls = node_class(spec['package'], spec['executable'])
            options = dict(NODE_OPTIONS.get(name, {}))
            if name == 'recorder' and executor_kind == 'events':
                options.update(RECORDER_FOR_EVENTS)
            node = cls(context=context, cli_args=args, use_global_arguments=False, **options)
        except (StartupError, ValueError, OSError, ImportError) as exc:
            if name in OPTIONAL:
                say(name, f'error: {exc}; the graph goes on without it')
                continue
            raise StartupError(f'[{name}] error: {exc}') from None
        nodes[name] = node
        try:
            check_parameter_overrides(node, args)
        except StartupError as exc:
            raise StartupError(f'[{name}] error: {exc}') from None


def _close(node) -> int:
    """close() (the recorder's bag, the driver's zero speeds, the selector's matrix),
    then destroy."""
    code = 0
    closer = getattr(node, 'close', None)
    try:
        if closer is not None:
            closer()
    except (ValueError, OSError) as exc:  # e.g. a bag that cannot be finished: the disk is full
        say(node.get_name(), f'error: {exc}')
        code = 1
    node.destroy_node()
    return code


def _stop(nodes: dict, stop: _Stop, spin_until, logger) -> None:
    """The orderly stop (see the module), on an executor of its own:
    the running one is shut down."""
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor(context=stop.context)
    for node in nodes.values():
        executor.add_node(node)
    try:
        for name in SOURCES:
            if name in nodes:
                node = nodes.pop(name)
                executor.remove_node(node)
                _close(node)
        settled = time.monotonic() + SETTLE
        spin_until(executor, logger, done=lambda: time.monotonic() >= settled, timeout_sec=0.05)
        for name in STOP_ORDER:
            if name in nodes:
                node = nodes.pop(name)
                executor.remove_node(node)
                _close(node)
        recorder = nodes.get('recorder')
        if recorder is not None and stop.context.ok():
            recorder.request_stop(stop.reason)
            # until the recorder shuts the context down
            spin_until(executor, logger, timeout_sec=POLL)
    finally:
        executor.shutdown(timeout_sec=1.0)


def run(specs, executor_kind: str = 'events') -> int:
    import rclpy
    from rclpy.executors import (
        ExternalShutdownException,
        MultiThreadedExecutor,
        SingleThreadedExecutor,
    )
    import rclpy.logging
    from rclpy.signals import SignalHandlerOptions

    from emobot_common import lifeline
    from emobot_common.ros.spin import StartupError, spin_until

    try:
        watch = lifeline.watch_runner('compose')
    except ValueError as exc:
        say('compose', f'error: {exc}')
        return 1
    context = rclpy.Context()
    rclpy.init(args=['compose'], context=context, signal_handler_options=SignalHandlerOptions.NO)
    stop = _Stop(context)
    nodes, code = {}, 0
    signal.signal(signal.SIGINT, stop.on_signal)
    signal.signal(signal.SIGTERM, stop.on_signal)
    try:
        try:
            _build(specs, context, executor_kind, nodes)
        except StartupError as exc:
            print(exc, file=sys.stderr, flush=True)
            return 1
        for name in SOURCES:
            if name in nodes and hasattr(nodes[name], 'end_run'):
                nodes[name].end_run = lambda: stop.request('end_time')
        if executor_kind == 'multi':
            executor = MultiThreadedExecutor(num_threads=len(nodes), context=context)
        elif executor_kind == 'events':
            from rclpy.experimental import EventsExecutor
            executor = EventsExecutor(context=context)
        else:
            executor = SingleThreadedExecutor(context=context)
        for node in nodes.values():
            executor.add_node(node)
        say('compose', f'{", ".join(nodes)} in one process on a {type(executor).__name__}')
        logger = rclpy.logging.get_logger('compose')
        if watch is not None:
            watch.arm()
        try:
            spin_until(executor, logger, done=lambda: stop.reason is not None, timeout_sec=POLL)
        finally:
            for node in nodes.values():
                executor.remove_node(node)
            executor.shutdown(timeout_sec=5.0)
        if stop.reason is not None:
            say('compose', f'stopping ({stop.reason})')
            _stop(nodes, stop, spin_until, logger)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:       # noqa: BLE001 - a bug in a callback: the traceback says where
        if context.ok():
            traceback.print_exc()
            code = 1
    finally:
        for name in list(nodes):
            code = max(code, _close(nodes.pop(name)))
        rclpy.try_shutdown(context=context)
    return code


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    return run(args.specs, args.executor)


if __name__ == '__main__':
    sys.exit(main())
