"""The bag writer (emobot_bag.bag) read back by rosbags and by mcap + mcap_ros2."""
import os
import sys

import pytest
from rosbags.typesys import Stores, get_typestore
import yaml

from emobot_bag import qos
from emobot_bag.bag import BagError, BagWriter

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

STORE = get_typestore(Stores.ROS2_JAZZY)
String = STORE.types['std_msgs/msg/String']
Range = STORE.types['sensor_msgs/msg/Range']
Header = STORE.types['std_msgs/msg/Header']
Time = STORE.types['builtin_interfaces/msg/Time']


def string(text):
    return bytes(STORE.serialize_cdr(String(data=text), 'std_msgs/msg/String'))


def reading(k):
    msg = Range(header=Header(stamp=Time(sec=k, nanosec=0), frame_id='ir_00_link'),
                radiation_type=1, field_of_view=0.1, min_range=0.1, max_range=0.8,
                range=float(k), variance=0.0)
    return bytes(STORE.serialize_cdr(msg, 'sensor_msgs/msg/Range'))


def write_bag(path, n, **options):
    writer = BagWriter(str(path), **options)
    writer.add_topic('/text', 'std_msgs/msg/String', [qos.profile(history='keep_last', depth=10)])
    writer.add_topic('/ir', 'sensor_msgs/msg/Range')
    writer.add_topic('/silent', 'std_msgs/msg/Bool')
    for k in range(n):
        writer.write('/text', string(f'm{k}'), log_time=1_000_000_000 + k * 50_000_000)
        writer.write('/ir', reading(k), log_time=1_000_000_000 + k * 50_000_000 + 1)
    return writer.close()


def test_a_bag_reads_back_with_both_readers_and_counts_agree(tmp_path):
    meta = write_bag(tmp_path / 'b', 200, chunk_size=2048)
    by_rosbags, counts = harness.read_with_rosbags(tmp_path / 'b')
    by_mcap, summary_counts, _, _ = harness.read_with_mcap(str(tmp_path / 'b'))
    assert counts == summary_counts == {'/text': 200, '/ir': 200, '/silent': 0}
    assert [m.data for m in by_rosbags['/text']] == [f'm{k}' for k in range(200)]
    assert [m.range for m in by_mcap['/ir']] == [float(k) for k in range(200)]
    assert meta == harness.metadata(tmp_path / 'b')
    assert meta['message_count'] == 400
    assert meta['starting_time']['nanoseconds_since_epoch'] == 1_000_000_000
    assert meta['duration']['nanoseconds'] == 199 * 50_000_000 + 1


def test_split_by_size_gives_numbered_files_that_add_up(tmp_path):
    meta = write_bag(tmp_path / 'b', 400, chunk_size=1024, split_size=4096)
    files = meta['relative_file_paths']
    assert len(files) > 2 and files == [f'b_{i}.mcap' for i in range(len(files))]
    assert sum(f['message_count'] for f in meta['files']) == 800
    _, counts = harness.read_with_rosbags(tmp_path / 'b')
    assert counts['/text'] == counts['/ir'] == 400


def test_split_by_duration_keeps_each_file_within_the_limit(tmp_path):
    meta = write_bag(tmp_path / 'b', 100, split_duration=1_000_000_000)  # 1 s of log time per file
    assert len(meta['files']) == 5     # 100 ticks of 50 ms = 4.95 s
    assert all(f['duration']['nanoseconds'] <= 1_000_000_000 for f in meta['files'])
    assert sum(f['message_count'] for f in meta['files']) == 200


def test_offered_qos_is_stored_as_rosbag2_v9_yaml(tmp_path):
    write_bag(tmp_path / 'b', 3)
    _, _, channels, _ = harness.read_with_mcap(str(tmp_path / 'b'))
    text = {c.topic: c.metadata['offered_qos_profiles'] for _, c in channels}['/text']
    assert yaml.safe_load(text) == [{'history': 'keep_last', 'depth': 10,
                                     'reliability': 'reliable', 'durability': 'volatile',
                                     'deadline': qos.INFINITE, 'lifespan': qos.INFINITE,
                                     'liveliness': 'automatic',
                                     'liveliness_lease_duration': qos.INFINITE,
                                     'avoid_ros_namespace_conventions': False}]


def test_a_recording_is_never_overwritten(tmp_path):
    write_bag(tmp_path / 'b', 1)
    with pytest.raises(BagError, match='refusing to overwrite'):
        BagWriter(str(tmp_path / 'b'))


def test_unknown_topics_and_writes_after_close_are_refused(tmp_path):
    writer = BagWriter(str(tmp_path / 'b'))
    with pytest.raises(BagError, match='/nowhere'):
        writer.write('/nowhere', b'', 0)
    writer.add_topic('/text', 'std_msgs/msg/String')
    writer.close()
    with pytest.raises(BagError, match='after close'):
        writer.write('/text', string('late'), 0)


def test_bad_qos_names_are_rejected():
    with pytest.raises(ValueError, match='reliability'):
        qos.profile(reliability='mostly')


def test_recording_qos_adapts_to_the_publishers():
    latched = qos.profile(durability='transient_local')
    volatile = qos.profile()
    best_effort = qos.profile(reliability='best_effort')
    assert qos.recording_qos([latched]) == {'reliability': 'reliable',
                                            'durability': 'transient_local'}
    assert qos.recording_qos([latched, volatile]) == {'reliability': 'reliable',
                                                      'durability': 'volatile'}
    assert qos.recording_qos([best_effort, volatile])['reliability'] == 'best_effort'


def test_infinite_and_finite_durations():
    assert qos.duration(-1) == qos.INFINITE == qos.duration(2**63 - 1)
    assert qos.duration(1_500_000_000) == {'sec': 1, 'nsec': 500_000_000}
