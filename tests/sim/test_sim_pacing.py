"""sim_node paced by a lockstep recorder (max_recorder_lag, recorder/progress; docs/interfaces.md).

A fake recorder next to the test controller hears /clock and reports each tick on
recorder/progress only a while later (a recorder that is slower than the graph).
"""
import collections
import time

import pytest
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from emobot_common.contract import TOPIC_CLOCK, TOPIC_RECORDER_PROGRESS
from emobot_common.ros.convert import stamp_to_sec
from emobot_common.ros.qos import PIPELINE

from sim_controller import Controller
from test_sim_node import run_to_end, wander

PERIOD = 0.05
GIVING_UP = 'going on without pacing'


class SlowRecorder:
    """Reports the ticks it hears on /clock `delay` wall seconds later, in order; `stop_after`
    ticks reported, it falls silent (a recorder that died). Every tick it hears is checked
    against what it had reported when the tick came: the pacing rule itself."""

    def __init__(self, controller, delay, stop_after=None):
        self.node = Node('fake_recorder', context=controller.context)
        controller.executor.add_node(self.node)
        self.delay, self.stop_after = delay, stop_after
        self.pending = collections.deque()
        self.reported = -1               # highest tick reported so far
        self.heard = []                  # (tick, highest tick reported when it came)
        self.pub = self.node.create_publisher(Clock, TOPIC_RECORDER_PROGRESS, PIPELINE)
        self.node.create_subscription(Clock, TOPIC_CLOCK, self.on_clock, PIPELINE)
        self.node.create_timer(0.005, self.on_timer)

    def on_clock(self, msg):
        tick = round(stamp_to_sec(msg.clock) / PERIOD)
        self.heard.append((tick, self.reported))
        self.pending.append((time.monotonic() + self.delay, msg))

    def on_timer(self):
        while self.pending and self.pending[0][0] <= time.monotonic():
            _, msg = self.pending.popleft()
            tick = round(stamp_to_sec(msg.clock) / PERIOD)
            if self.stop_after is not None and tick >= self.stop_after:
                self.pending.clear()
                return
            self.reported = max(self.reported, tick)
            self.pub.publish(msg)


def run_paced(env, end_time, delay, stop_after=None, lockstep=True, **params):
    controller = Controller(int(env['ROS_DOMAIN_ID']), wander)
    recorder = SlowRecorder(controller, delay, stop_after)
    log = run_to_end(controller, env, lockstep=lockstep, seed=3, end_time=end_time, **params)
    return controller, recorder, log


def test_the_simulator_never_runs_more_than_max_recorder_lag_ahead_and_the_run_is_unchanged(
        ros_env):
    lag, end_time = 4, 2.0
    controller, recorder, log = run_paced(ros_env, end_time, delay=0.1, max_recorder_lag=lag)
    ticks = round(end_time / PERIOD) + 1
    assert 'at most 4 ticks ahead of the recorder' in log and GIVING_UP not in log
    assert list(dict.fromkeys(tick for tick, _ in recorder.heard)) == list(range(ticks))
    ahead = [tick - reported for tick, reported in recorder.heard]
    # Only the first tick (published before any answer) and the ticks the lag allows:
    assert all(a <= lag for a in ahead[1:]), ahead
    # The recorder was slow enough that the simulator did wait for it, again and again.
    assert ahead.count(lag) >= 5, ahead
    assert sorted(controller.truth) == pytest.approx([k * PERIOD for k in range(ticks)])


def test_a_recorder_that_falls_silent_does_not_hang_the_run_and_is_named_once(ros_env):
    controller, recorder, log = run_paced(ros_env, 3.0, delay=0.0, stop_after=10,
                                          max_recorder_lag=3, recorder_timeout=0.5)
    assert log.count(GIVING_UP) == 1, log
    assert ('no word on recorder/progress for 0.5 s (recorder at t=0.45 s, simulator at t=0.60 s)'
            in log)
    assert 'end_time 3 s reached' in log
    assert sorted(controller.truth) == pytest.approx([k * PERIOD for k in range(61)])


def test_no_pacing_at_real_time(ros_env):
    """Not in lockstep there is nothing to wait for: max_recorder_lag is ignored."""
    controller, recorder, log = run_paced(ros_env, 1.0, delay=0.0, stop_after=0,
                                          max_recorder_lag=1, recorder_timeout=0.1, lockstep=False,
                                          speed=4.0)
    assert 'ahead of the recorder' not in log and GIVING_UP not in log
    assert recorder.reported == -1 and 'end_time 1 s reached' in log
