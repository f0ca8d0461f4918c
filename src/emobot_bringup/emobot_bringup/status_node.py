"""The console status line of `scripts/emobot run`, fed from the running graph (status_line.py).

The runner holds an rclpy node of its own, on the run's domain (runner_node.py), that reads
ivs/state and selection with a history of one and best effort, and is never
spun in between: at each redraw it takes what is there, the latest message of
each topic. So the graph's per-tick messages cost the runner nothing between
redraws and nobody waits for it.
"""
import shutil
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from emobot_common import contract
from emobot_common.ros.convert import stamp_to_sec
from emobot_common.ros.lean_node import LeanEntities
from emobot_interfaces.msg import InternalValues, Selection

from emobot_bringup.runner_node import runner_context
from emobot_bringup.status_line import Snapshot, SpeedMeter, StatusLine, bag_bytes, format_status

LATEST = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                    reliability=ReliabilityPolicy.BEST_EFFORT)


class _Watch(LeanEntities, Node):
    def __init__(self, context):
        super().__init__('run_status', context=context, start_parameter_services=False)
        self.values = None
        self.selection = None
        self.create_subscription(InternalValues, contract.TOPIC_IVS_STATE, self._on_values, LATEST)
        self.create_subscription(Selection, contract.TOPIC_SELECTION, self._on_selection, LATEST)

    def _on_values(self, msg):
        self.values = msg

    def _on_selection(self, msg):
        self.selection = msg


class ConsoleStatus:
    """`update()` from the runner's loop writes the line when it is due; `close()` ends it."""

    def __init__(self, env: dict, bag=None, wall_stamps=False, stream=sys.stdout):
        """wall_stamps: the source stamps with the wall clock (the hardware driver), so the time
        shown is counted from the first tick seen instead."""
        self._stream = stream
        self._bag = bag
        self._line = StatusLine(tty=stream.isatty())
        self._speed = SpeedMeter()
        self._origin = None if wall_stamps else 0.0
        self._context = runner_context(env)
        self._node = _Watch(self._context)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)

    def _take_latest(self):
        for _ in range(4):  # one callback per call: each subscription, and some slack
            self._executor.spin_once(timeout_sec=0)

    def snapshot(self) -> Snapshot:
        self._take_latest()
        values, selection = self._node.values, self._node.selection
        snap = Snapshot(bag_bytes=None if self._bag is None else bag_bytes(self._bag))
        if values is not None:
            stamp = stamp_to_sec(values.header.stamp)
            if self._origin is None:
                self._origin = stamp
            snap.time = stamp - self._origin
            snap.speed = self._speed.add(time.monotonic(), snap.time)
            snap.values = tuple(zip(values.names, values.values))
        if selection is not None:
            snap.behaviour = selection.behaviour
            snap.box = tuple(
                (axis, contract.LEVELS[level] if level < len(contract.LEVELS) else str(level))
                for axis, level in zip(selection.axes, selection.levels))
        return snap

    def update(self, now: float) -> None:
        if self._line.due(now):
            self._draw()

    def _draw(self) -> None:
        snap = self.snapshot()
        if snap.time is None:               # the graph has not ticked yet
            return
        width = shutil.get_terminal_size().columns if self._line.tty else None
        self._write(self._line.render(format_status(snap, width)))

    def _write(self, text: str) -> None:
        try:
            self._stream.write(text)
            self._stream.flush()
        except (OSError, ValueError):
            pass            # the terminal is gone (SIGHUP): the run goes on

    def end_line(self) -> None:
        """Before other output on the terminal: the status line is ended, not written over."""
        self._write(self._line.finish())

    def close(self) -> None:
        """The last state stays: on a terminal the line drawn, elsewhere one more line."""
        if not self._line.tty:
            self._draw()
        self.end_line()
        self._executor.shutdown()
        self._node.destroy_node()
        rclpy.try_shutdown(context=self._context)
