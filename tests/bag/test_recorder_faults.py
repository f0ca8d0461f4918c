"""The recorder under faults (issue 16): killed at real time, a full disk."""
import os
import resource
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import scenario  # noqa: E402

pytestmark = pytest.mark.skipif(not harness.RECORDER.exists(), reason='workspace not built')
BAG_RECOVER = harness.RECORDER.with_name('bag_recover')


def recover(env, *args):
    return subprocess.run([str(BAG_RECOVER), *map(str, args)], env=env, capture_output=True,
                          text=True, timeout=harness.TIMEOUT)


def test_a_killed_recorder_loses_at_most_the_last_chunk_period(ros_env, tmp_path):
    """With chunks far larger than the run, only chunk_period puts messages on disk: before it
    a recorder killed at real time lost everything since its last full 1 MiB chunk (about 6 s)."""
    bag = tmp_path / 'killed'
    ticks = 60
    recorder = harness.start_recorder(ros_env, bag, chunk_size=2**30, chunk_period=0.2)
    publisher = harness.start_publisher(ros_env, ticks)
    harness.wait_done(publisher)
    expected = scenario.messages_per_topic(ticks)
    # The tally is refreshed when a chunk has gone to disk; wait (bounded) until all are there.
    harness.wait_for_tally(bag, expected, recorder, key='written')
    recorder.kill()
    recorder.communicate(timeout=harness.TIMEOUT)
    harness.finish_publisher(publisher)
    done = recover(ros_env, bag)
    assert done.returncode == 0, done.stderr
    _, counts = harness.read_with_rosbags(str(bag))
    for topic, published in expected.items():
        assert counts.get(topic) == published, topic


def _limit_file_size(limit):
    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def test_a_full_disk_stops_the_recorder_naming_the_file_and_the_bag_is_recovered_elsewhere(
        ros_env, tmp_path):
    """A file-size limit makes every write past it fail as a full disk does (EFBIG for ENOSPC)."""
    bag = tmp_path / 'full'
    ros_env = dict(ros_env, RCUTILS_LOGGING_USE_STDOUT='1')
    recorder = harness.start_recorder(ros_env, bag, preexec_fn=_limit_file_size(60_000),
                                      chunk_size=4096, use_sim_time='true')
    publisher = harness.start_publisher(ros_env, 400)
    try:
        out, _ = recorder.communicate(timeout=120)
    finally:
        publisher.kill()
        publisher.communicate()
    assert recorder.returncode == 1, out
    assert f'{bag}/full_0.mcap: cannot write' in out
    assert 'Traceback' not in out
    # The complete chunks are intact: recovered into another directory, the original untouched.
    before = sorted(os.listdir(bag))
    done = recover(ros_env, bag, '--out', tmp_path / 'elsewhere')
    assert done.returncode == 0, done.stderr
    assert sorted(os.listdir(bag)) == before
    _, counts = harness.read_with_rosbags(str(tmp_path / 'elsewhere'))
    assert counts.get('/clock', 0) > 10
    tally = harness.read_tally(str(tmp_path / 'elsewhere'))
    assert tally['recovered'] is True and tally['totals']['written'] == sum(counts.values())


def test_bag_recover_names_an_output_it_cannot_use(ros_env, tmp_path):
    (tmp_path / 'bag').mkdir()
    (tmp_path / 'bag' / 'bag_0.mcap').write_bytes(b'\x89MCAP0\r\n')
    (tmp_path / 'taken').mkdir()
    (tmp_path / 'taken' / 'x').write_text('x')
    done = recover(ros_env, tmp_path / 'bag', '--out', tmp_path / 'taken')
    assert done.returncode == 1
    assert f'{tmp_path / "taken"}: exists and is not an empty directory' in done.stderr
