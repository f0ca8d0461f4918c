"""recorder_node in a lossless lockstep run: progress on recorder/progress, the drain at SIGINT."""
import os
import signal
import sys

import pytest
from rosgraph_msgs.msg import Clock

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from emobot_common.contract import TOPIC_RECORDER_PROGRESS  # noqa: E402
from emobot_common.ros.convert import stamp_to_sec  # noqa: E402

import harness  # noqa: E402
import scenario  # noqa: E402
from support.probe import TopicProbe  # noqa: E402

pytestmark = pytest.mark.skipif(not harness.RECORDER.exists(), reason='workspace not built')


def test_sigint_while_messages_still_come_takes_them_all_before_closing(ros_env, tmp_path):
    """SIGINT as soon as the first tick is in: the recorder goes on taking until its readers
    are idle, so the bag holds the whole scenario (before, it closed at once and lost the rest)."""
    ticks = 300
    bag = str(tmp_path / 'bag')
    # A generous idle time: the scenario publisher must not look finished when the shared
    # machine pauses it for a moment (in a run the sensor source has stopped before the SIGINT).
    recorder = harness.start_recorder(ros_env, bag, drain_idle=2.0, drain_timeout=30.0)
    publisher = harness.start_publisher(ros_env, ticks)
    harness.wait_for_tally(bag, {'/clock': 1}, recorder)
    recorder.send_signal(signal.SIGINT)
    harness.wait_done(publisher)
    out, _ = recorder.communicate(timeout=harness.TIMEOUT)
    code, log = recorder.returncode, out
    harness.finish_publisher(publisher)
    assert code == 0, log
    assert 'SIGINT: taking what is queued before closing the bag' in log
    drained = next(line for line in log.splitlines() if 'queued messages in' in line)
    assert int(drained.split('took ')[1].split(' queued')[0]) > 0, log
    print(drained)
    tally = harness.read_tally(bag)
    assert tally['closed'] and tally['totals']['dropped'] == 0
    _, counts = harness.read_with_rosbags(bag)
    expected = scenario.messages_per_topic(ticks)
    assert {topic: counts.get(topic) for topic in expected} == expected  # besides: our own /rosout


def test_progress_reports_the_written_clock_once_per_period_and_is_not_recorded(ros_env, tmp_path):
    ticks = 120
    bag = str(tmp_path / 'bag')
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), {TOPIC_RECORDER_PROGRESS: (Clock, False)},
                       keep=[TOPIC_RECORDER_PROGRESS])
    try:
        recorder = harness.start_recorder(ros_env, bag, progress_period=0.5)
        # The first reports go out as soon as the scenario starts: the probe must be matched
        # before. (Its reader seen by the recorder is what counts; the probe seeing the
        # recorder's writer comes with the same discovery exchange, and a moment more lets both
        # sides finish it.)
        assert probe.spin_until(lambda: probe.node.count_publishers(TOPIC_RECORDER_PROGRESS) > 0,
                                harness.TIMEOUT), 'the probe never saw the recorder'
        probe.spin_until(lambda: False, 1.0)
        publisher = harness.start_publisher(ros_env, ticks)
        harness.wait_done(publisher)
        harness.wait_for_tally(bag, {'/clock': ticks}, recorder)
        last = round(scenario.stamp(ticks - 1) // 0.5 * 0.5, 3)
        probe.spin_until(lambda: any(round(stamp_to_sec(m.clock), 3) == last
                                     for m in probe.messages[TOPIC_RECORDER_PROGRESS]),
                         harness.TIMEOUT)
        code, log = harness.stop(recorder, signal.SIGINT)
        harness.finish_publisher(publisher)
    finally:
        probe.close()
    assert code == 0, log
    reported = [round(stamp_to_sec(m.clock), 3) for m in probe.messages[TOPIC_RECORDER_PROGRESS]]
    assert reported == [round(0.5 * i, 3) for i in range(int(last / 0.5) + 1)]
    _, counts = harness.read_with_rosbags(bag)
    assert '/' + TOPIC_RECORDER_PROGRESS not in counts and counts['/clock'] == ticks
