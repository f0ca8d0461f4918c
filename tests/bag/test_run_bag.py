"""A real `scripts/emobot run --speed max` records a full bag; analyze matches its ground truth.

The run is the issue's 10 simulated minutes (about 2-5 minutes of wall time);
`EMOBOT_BAG_RUN_DURATION=20 scripts/emobot test tests/bag/test_run_bag.py` is a quick check of it.
"""
import json
import math
import os
import re
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from emobot_common import contract  # noqa: E402

from emobot_bag.analyze import analyze  # noqa: E402
import harness  # noqa: E402

RUN = harness.ROOT / 'install' / 'emobot_bringup' / 'lib' / 'emobot_bringup' / 'run'
DURATION = float(os.environ.get('EMOBOT_BAG_RUN_DURATION', '600'))
PERIOD = 0.05

pytestmark = [pytest.mark.skipif(not RUN.exists(), reason='workspace not built'), pytest.mark.slow]


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('run')
    bag, run_dir = tmp / 'bag', tmp / 'run'
    env = dict(os.environ, ROS_LOG_DIR=str(tmp / 'ros_log'), PYTHONUNBUFFERED='1')
    done = subprocess.run([str(RUN), '--duration', str(DURATION), '--speed', 'max',
                           '--bag', str(bag), '--run-dir', str(run_dir)],
                          env=env, capture_output=True, text=True, timeout=120 + 2 * DURATION)
    assert done.returncode == 0, done.stdout + done.stderr
    sim_log = (run_dir / 'logs' / 'sim.log').read_text()
    ticks = int(re.search(r'reached after (\d+) ticks', sim_log).group(1))
    return str(bag), run_dir, ticks


def test_the_run_bag_is_complete_for_both_readers_and_the_counts_agree(run):
    bag, run_dir, _ = run
    meta = harness.metadata(bag)
    from_metadata = {t['topic_metadata']['name']: t['message_count']
                     for t in meta['topics_with_message_count']}
    tally = harness.read_tally(bag)
    assert tally['closed']
    assert tally['totals']['received'] == tally['totals']['written'] == meta['message_count']
    # Every publisher keeps samples until its reliable readers have them (WRITER_DEPTH = 100,
    # LATCHED_WRITER_DEPTH = 10 for the transient-local ones, qos.py), so nothing should be lost;
    # a latched topic is still let off, because its writer holds only 10 changes and cannot repair
    # an 11th on a machine loaded enough to starve the recorder. (The graph reports no depth of
    # remote endpoints.)
    latched = {t['topic_metadata']['name'] for t in meta['topics_with_message_count']
               if any(q['durability'] == 'transient_local'
                      for q in t['topic_metadata']['offered_qos_profiles'])}
    dropped = {topic: t['dropped'] for topic, t in tally['topics'].items() if t['dropped']}
    assert set(dropped) <= latched, dropped
    print(f'dropped on latched topics: {dropped}')
    by_rosbags, rosbags_counts = harness.read_with_rosbags(bag)
    by_mcap, summary_counts, _, _ = harness.read_with_mcap(bag)
    for topic, count in from_metadata.items():
        assert (count == tally['topics'].get(topic, {}).get('written', 0) == rosbags_counts[topic]
                == summary_counts[topic] == len(by_rosbags.get(topic, []))
                == len(by_mcap.get(topic, []))), topic
    log = (run_dir / 'logs' / 'recorder.log').read_text()
    assert (f'total: received {meta["message_count"]}, written {meta["message_count"]}, '
            f'dropped {tally["totals"]["dropped"]}') in log


def stamps(messages):
    return {round((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9) / PERIOD) for m in messages}


def test_once_a_topic_is_matched_no_tick_is_missing_up_to_the_end(run):
    """Every tick from a topic's first recorded one to the last tick of the run is in the bag.

    The first ticks can be missing: the simulator waits only for a cmd_vel publisher,
    not until the recorder's readers are matched (pre-subscribing, contract_topics.py,
    makes that gap 0 on an idle machine; under load DDS matching takes longer).
    """
    bag, _, ticks = run
    by_rosbags, _ = harness.read_with_rosbags(bag)
    late = {}
    for topic in ['/' + contract.ir_topic(i) for i in range(contract.NUM_IR)] + [
            '/odom', '/ground_truth/odom', '/light/right', '/light/ceiling', '/contacts',
            '/virtual/state', '/ivs/state', '/selection']:
        recorded = stamps(by_rosbags[topic])
        assert recorded == set(range(min(recorded), ticks)), topic
        late[topic] = min(recorded)
    clock = {round((m.clock.sec + m.clock.nanosec * 1e-9) / PERIOD) for m in by_rosbags['/clock']}
    assert clock == set(range(min(clock), ticks))
    print(f'ticks missing at the start: {max(late.values())} at most, of {ticks}')


def test_analyze_matches_the_ground_truth_of_the_run(run, tmp_path):
    bag, _, ticks = run
    summary, written, notes = analyze(bag, str(tmp_path))
    assert notes == [] and len(written) == 5
    by_rosbags, _ = harness.read_with_rosbags(bag)
    truth = by_rosbags['/ground_truth/odom']
    xy = [(m.pose.pose.position.x, m.pose.pose.position.y) for m in truth]
    distance = sum(math.dist(a, b) for a, b in zip(xy, xy[1:]))
    assert summary['distance_travelled'] == pytest.approx(distance, rel=1e-9)
    def seconds(m):
        return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9

    assert summary['duration'] == pytest.approx(seconds(truth[-1]) - seconds(truth[0]), abs=1e-6)
    assert seconds(truth[-1]) == pytest.approx((ticks - 1) * PERIOD, abs=1e-6)
    assert summary['contacts'] == by_rosbags['/contacts'][-1].count
    virtual = by_rosbags['/virtual/state']
    for key, name in (('food_found', 'food'), ('home_visits', 'home')):
        on = [bool(getattr(v, name)) for v in virtual]
        assert summary[key] == sum(1 for a, b in zip([False] + on, on) if b and not a), key
    selection = by_rosbags['/selection']
    assert sum(summary['time_per_behaviour'].values()) == pytest.approx(
        seconds(selection[-1]) - seconds(selection[0]), abs=1e-6)
    chosen = {m.behaviours[list(m.weights).index(max(m.weights))]
              for m in by_rosbags['/selection']}
    assert set(summary['time_per_behaviour']) == chosen
    ivs = [dict(zip(m.names, m.values)) for m in by_rosbags['/ivs/state']]
    drives = [sum(abs(v[d]) for v in ivs) / len(ivs) for d in contract.DRIVES]
    assert summary['mean_abs_drive'] == pytest.approx(sum(drives) / 4, rel=1e-9)
    assert json.loads((tmp_path / 'summary.json').read_text()) == summary
