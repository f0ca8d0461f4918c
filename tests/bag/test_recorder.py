"""recorder_node with real publisher processes: complete bags, SIGKILL and recovery (issue 8)."""
import os
import signal
import subprocess
import sys

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
import pytest
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from emobot_bag import msgdefs  # noqa: E402
from emobot_bag.analyze import analyze  # noqa: E402
import harness  # noqa: E402
import scenario  # noqa: E402

pytestmark = [pytest.mark.skipif(not harness.RECORDER.exists(), reason='workspace not built'),
              pytest.mark.slow]

TICKS = 120


def record(ros_env, bag, ticks, **params):
    """Start the recorder, then the scenario; return both once the recorder has every message."""
    recorder = harness.start_recorder(ros_env, bag, **params)
    publisher = harness.start_publisher(ros_env, ticks)
    harness.wait_done(publisher)
    tally = harness.wait_for_tally(bag, scenario.messages_per_topic(ticks), recorder)
    return recorder, publisher, tally


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """One recording shared by the tests of a complete bag (SIGINT at the end)."""
    from emobot_bringup.domains import DomainLease
    tmp = tmp_path_factory.mktemp('recorded')
    with DomainLease() as domain_id:
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_LOG_DIR=str(tmp / 'ros_log'),
                   PYTHONUNBUFFERED='1')
        bag = str(tmp / 'run')
        # Small chunks and files, so that chunking and splitting are exercised on a short run.
        recorder, publisher, _ = record(env, bag, TICKS, use_sim_time='true', chunk_size=4096,
                                        split_size=40000)
        code, log = harness.stop(recorder, signal.SIGINT)
        harness.finish_publisher(publisher)
    return bag, code, log


def test_sigint_closes_the_bag_and_logs_the_tally(recorded):
    bag, code, log = recorded
    assert code == 0, log
    tally = harness.read_tally(bag)
    assert tally['closed'] is True
    assert tally['totals']['received'] == tally['totals']['written']
    assert tally['totals']['dropped'] == 0
    assert (f'total: received {tally["totals"]["received"]}, written {tally["totals"]["written"]}'
            in log)


def test_every_topic_is_recorded_with_the_published_count(recorded):
    bag = recorded[0]
    _, counts = harness.read_with_rosbags(bag)
    for topic, published in scenario.messages_per_topic(TICKS).items():
        assert counts.get(topic) == published, topic


def test_counts_agree_between_metadata_summary_tally_and_both_readers(recorded):
    bag = recorded[0]
    meta = harness.metadata(bag)
    from_metadata = {t['topic_metadata']['name']: t['message_count']
                     for t in meta['topics_with_message_count']}
    tally = {name: t['written'] for name, t in harness.read_tally(bag)['topics'].items()}
    by_rosbags, rosbags_counts = harness.read_with_rosbags(bag)
    by_mcap, summary_counts, _, _ = harness.read_with_mcap(bag)
    decoded_rosbags = {t: len(m) for t, m in by_rosbags.items()}
    decoded_mcap = {t: len(m) for t, m in by_mcap.items()}
    recorded_topics = {t for t, n in from_metadata.items() if n}
    assert recorded_topics == set(tally) == set(decoded_rosbags) == set(decoded_mcap)
    for topic in recorded_topics:
        assert (from_metadata[topic] == tally[topic] == rosbags_counts[topic]
                == summary_counts[topic] == decoded_rosbags[topic] == decoded_mcap[topic]), topic
    assert meta['message_count'] == sum(from_metadata.values())
    assert sum(f['message_count'] for f in meta['files']) == meta['message_count']


def test_the_bag_has_the_rosbag2_jazzy_form(recorded):
    bag = recorded[0]
    meta = harness.metadata(bag)
    assert (meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
            and meta['ros_distro'] == 'jazzy')
    name = os.path.basename(bag)
    assert len(meta['relative_file_paths']) > 1, 'split_size should have split the run'
    assert meta['relative_file_paths'] == [f'{name}_{i}.mcap'
                                           for i in range(len(meta['relative_file_paths']))]
    assert sorted(os.listdir(bag)) == sorted(meta['relative_file_paths'] + ['metadata.yaml',
                                                                           'recorder_tally.json'])
    _, _, channels, headers = harness.read_with_mcap(bag)
    assert all(h.profile == 'ros2' for h in headers)
    for schema, channel in channels:
        assert schema.encoding == 'ros2msg' and channel.message_encoding == 'cdr'
        assert schema.data.decode() == msgdefs.full_definition(schema.name)
        assert channel.metadata['topic_type_hash'] == msgdefs.type_hash(schema.name)
        offered = yaml.safe_load(channel.metadata['offered_qos_profiles'])
        assert offered and all(p['reliability'] == 'reliable' for p in offered), channel.topic
    for path in meta['relative_file_paths']:
        with open(os.path.join(bag, path), 'rb') as handle:
            reader = make_reader(handle)
            summary = reader.get_summary()
            assert (summary.chunk_indexes
                    and all(c.compression == 'zstd' for c in summary.chunk_indexes))
            records = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
            assert len(records) == 1
            assert yaml.safe_load(records[0].metadata['serialized_metadata'])['version'] == 9
    latched = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
               for t in meta['topics_with_message_count']}['/behaviour']
    assert latched[0]['durability'] == 'transient_local'


def test_messages_decode_to_what_was_published_in_order(recorded):
    bag = recorded[0]
    by_rosbags, _ = harness.read_with_rosbags(bag)
    by_mcap, _, _, _ = harness.read_with_mcap(bag)
    for topic in ('/' + t for t in scenario.IR_TOPICS):
        assert [m.range for m in by_rosbags[topic]] == [float(k) for k in range(TICKS)]
        assert [m.range for m in by_mcap[topic]] == [float(k) for k in range(TICKS)]
    assert [m.data for m in by_rosbags['/behaviour']] == [scenario.FIRST, scenario.SECOND]
    assert by_mcap['/selector/matrix_info'][0].data == scenario.matrix_info_json()


def test_log_time_follows_the_sim_clock_under_use_sim_time(recorded):
    """Log time = receive time on the node clock: simulated seconds, not 1.8e9 s of wall time."""
    meta = harness.metadata(recorded[0])
    start = meta['starting_time']['nanoseconds_since_epoch'] * 1e-9
    end = start + meta['duration']['nanoseconds'] * 1e-9
    assert 0.0 <= start and end <= scenario.stamp(TICKS) + 1.0


def test_analyze_summary_matches_the_published_run(recorded, tmp_path):
    summary, written, notes = analyze(recorded[0], str(tmp_path / 'analysis'))
    expected = scenario.expected_summary(TICKS)
    assert notes == []
    for name in ('trajectory.png', 'internal_values.png', 'behaviour_timeline.png',
                 'priority_matrix.png', 'summary.json'):
        path = tmp_path / 'analysis' / name
        assert (str(path) in written
                and path.stat().st_size > (1000 if name.endswith('.png') else 100))
    for key in ('food_found', 'home_visits', 'contacts'):
        assert summary[key] == expected[key], key
    for key in ('mean_abs_drive', 'distance_travelled', 'duration'):
        assert summary[key] == pytest.approx(expected[key], abs=1e-6), key
    assert summary['time_per_behaviour'] == pytest.approx(expected['time_per_behaviour'], abs=1e-6)


def complete_chunk_messages(path):
    """Messages of the complete chunks of a truncated file, read with mcap's own stream reader."""
    count = 0
    with open(path, 'rb') as handle:
        try:
            for record in StreamReader(handle, validate_crcs=True).records:
                count += isinstance(record, Message)
        except (McapError, EOFError, ValueError):
            pass
    return count


def test_sigkill_leaves_complete_chunks_that_bag_recover_makes_a_complete_bag(ros_env, tmp_path):
    bag = str(tmp_path / 'killed')
    chunk_size = 4096
    ticks = 200
    recorder, publisher, tally = record(ros_env, bag, ticks, chunk_size=chunk_size)
    recorder.kill()
    recorder.communicate(timeout=harness.TIMEOUT)
    harness.finish_publisher(publisher)
    assert not os.path.exists(os.path.join(bag, 'metadata.yaml'))
    broken = os.path.join(bag, 'killed_0.mcap')
    with open(broken, 'rb') as handle:
        try:
            summary = make_reader(handle).get_summary()
        except (McapError, EOFError, ValueError):
            summary = None
    assert summary is None, 'a killed writer cannot have written the summary'
    in_chunks = complete_chunk_messages(broken)
    # The tally on disk never claims more than the complete chunks hold (it was wrong by a whole
    # chunk and more, counting what was still in memory).
    assert harness.read_tally(bag)['totals']['written'] <= in_chunks
    # At most the chunk being built is lost; no message of the run is smaller than 30 bytes as a
    # record. (The tally is from before the kill: more may have come and been written since.)
    assert in_chunks >= tally['totals']['received'] - chunk_size // 30

    done = subprocess.run([str(harness.RECORDER.with_name('bag_recover')), bag], env=ros_env,
                          capture_output=True, text=True, timeout=harness.TIMEOUT)
    assert done.returncode == 0, done.stderr
    assert f'{in_chunks} messages' in done.stdout
    assert os.path.exists(broken + '.broken')
    by_rosbags, counts = harness.read_with_rosbags(bag)
    by_mcap, summary_counts, _, _ = harness.read_with_mcap(bag)
    meta = harness.metadata(bag)
    assert (meta['message_count'] == in_chunks == sum(counts.values())
            == sum(summary_counts.values()))
    # The tally the killed recorder left, corrected by bag_recover, says just what the bag holds.
    after = harness.read_tally(bag)
    assert after['recovered'] is True and after['totals']['written'] == in_chunks
    assert {t: e['written'] for t, e in after['topics'].items() if e['written']} == counts
    assert (sum(len(m) for m in by_rosbags.values()) == sum(len(m) for m in by_mcap.values())
            == in_chunks)
    kept = [m.range for m in by_mcap['/ir/range_00']]
    assert kept == [float(k) for k in range(len(kept))] and len(kept) > ticks // 2


def test_topics_parameter_limits_the_recording(ros_env, tmp_path):
    bag = str(tmp_path / 'some')
    recorder = harness.start_recorder(ros_env, bag, topics="['/clock','/ir/range_00']")
    # The scenario waits for a subscriber on every topic: the second recorder gives the others one,
    # and the two recorded topics must have both before the first tick.
    publisher = harness.start_publisher(ros_env, 20, require=[('/clock', 2), ('/ir/range_00', 2)])
    others = harness.start_recorder(ros_env, str(tmp_path / 'all'))
    harness.wait_done(publisher)
    harness.wait_for_tally(bag, {'/clock': 20, '/ir/range_00': 20}, recorder)
    code, log = harness.stop(recorder, signal.SIGINT)
    harness.stop(others, signal.SIGINT)
    harness.finish_publisher(publisher)
    assert code == 0, log
    _, counts = harness.read_with_rosbags(bag)
    assert counts == {'/clock': 20, '/ir/range_00': 20}


def test_a_publisher_of_another_type_than_the_contract_is_recorded_with_its_type(
        ros_env, tmp_path):
    """cmd_vel as plain Twist: the TwistStamped subscription made before discovery is replaced."""
    bag = str(tmp_path / 'twist')
    recorder = harness.start_recorder(ros_env, bag)
    publisher = harness.start_publisher(ros_env, 20, twist=True)
    harness.wait_done(publisher)
    harness.wait_for_tally(bag, {'/cmd_vel': 20, '/clock': 20}, recorder)
    code, log = harness.stop(recorder, signal.SIGINT)
    harness.finish_publisher(publisher)
    assert code == 0, log
    assert 'recording /cmd_vel [geometry_msgs/msg/Twist]' in log
    by_rosbags, counts = harness.read_with_rosbags(bag)
    assert counts['/cmd_vel'] == 20
    assert [m.linear.x for m in by_rosbags['/cmd_vel']] == [scenario.SPEED] * 20
