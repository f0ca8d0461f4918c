"""Starting the recorder and the scenario publisher as real processes, and checking bags.

The readers used here (rosbags AnyReader; mcap's reader with mcap_ros2's decoder)
share no code with emobot_bag's writer.
"""
import glob
import json
import os
from pathlib import Path
import subprocess
import sys
import time

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
import yaml

ROOT = Path(__file__).resolve().parents[2]
RECORDER = ROOT / 'install' / 'emobot_bag' / 'lib' / 'emobot_bag' / 'recorder_node'
PUBLISHER = Path(__file__).with_name('scenario_publisher.py')
TIMEOUT = 60.0


def start_recorder(env, bag, preexec_fn=None, **params):
    args = [str(RECORDER), '--ros-args', '-p', f'bag:={bag}', '-p', 'discovery_period:=0.1']
    for name, value in params.items():
        args += ['-p', f'{name}:={value}']
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, preexec_fn=preexec_fn)


def start_publisher(env, ticks, require=(), twist=False):
    args = [sys.executable, str(PUBLISHER), '--ticks', str(ticks)] + (['--twist'] if twist else [])
    for topic, count in require:
        args += ['--require', f'{topic}={count}']
    return subprocess.Popen(args, env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def wait_done(publisher):
    line = publisher.stdout.readline().strip()
    assert line == 'DONE', (
        f'publisher said {line!r}: {publisher.stderr.read() if line == "" else ""}')


def read_tally(bag):
    try:
        with open(os.path.join(bag, 'recorder_tally.json'), encoding='utf-8') as handle:
            return json.load(handle)
    except (OSError, ValueError):
        return None


def wait_for_tally(bag, expected, recorder, key='received'):
    """Poll the recorder's periodic tally until every expected topic has its count of `key`."""
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        assert recorder.poll() is None, recorder.stdout.read()
        tally = read_tally(bag)
        if tally and all(tally['topics'].get(t, {}).get(key, 0) >= n for t, n in expected.items()):
            return tally
        time.sleep(0.1)
    raise AssertionError(
        f'recorder did not receive {expected} in {TIMEOUT} s; tally: {read_tally(bag)}')


def stop(process, sig):
    process.send_signal(sig)
    try:
        out, _ = process.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        process.kill()
        out, _ = process.communicate()
        raise AssertionError(f'process did not stop on {sig}: {out}')
    return process.returncode, out


def finish_publisher(publisher):
    publisher.stdin.close()
    publisher.wait(timeout=TIMEOUT)


def metadata(bag):
    with open(os.path.join(bag, 'metadata.yaml'), encoding='utf-8') as handle:
        return yaml.safe_load(handle)['rosbag2_bagfile_information']


def read_with_rosbags(bag):
    """{topic: [decoded messages]} and {topic: count} as AnyReader sees them."""
    decoded = {}
    with AnyReader([Path(bag)]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        for connection, _, raw in reader.messages():
            decoded.setdefault(connection.topic, []).append(
                reader.deserialize(raw, connection.msgtype))
    return decoded, counts


def read_with_mcap(bag):
    """{topic: [decoded messages]}, {topic: summaries' count}, [(schema, channel)], headers."""
    decoded, counts, channels, headers = {}, {}, [], []
    for path in sorted(glob.glob(os.path.join(bag, '*.mcap'))):
        with open(path, 'rb') as handle:
            reader = make_reader(handle, decoder_factories=[DecoderFactory()])
            headers.append(reader.get_header())
            summary = reader.get_summary()
            assert summary is not None and summary.statistics is not None, f'{path}: no summary'
            for channel_id, channel in summary.channels.items():
                counts[channel.topic] = (
                    counts.get(channel.topic, 0)
                    + summary.statistics.channel_message_counts.get(channel_id, 0))
                channels.append((summary.schemas[channel.schema_id], channel))
            for _, channel, _, message in reader.iter_decoded_messages(log_time_order=False):
                decoded.setdefault(channel.topic, []).append(message)
    return decoded, counts, channels, headers
