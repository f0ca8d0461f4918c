"""The running graph's IVS node computes what ivs_replay computes from the same inputs (issue 5).

A lockstep run of the whole graph is recorded; the `virtual/state` inputs the
IVS node received are taken from the bag, replayed through `ivs_replay`, and the
result must equal the `ivs/state` the node published, tick by tick. The bag is
read with mcap's reader and the mcap_ros2 decoder, not with our own code.
"""
import glob
import os
import subprocess

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from emobot_common.contract import (
    INTERNAL_VALUES,
    TOPIC_IVS_STATE,
    TOPIC_VIRTUAL_STATE,
    VIRTUAL_SENSORS,
)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')


def stamped_values(bag_dir, topic):
    """{stamp: {name: value}} of virtual/state or ivs/state, from every file of the bag."""
    values = {}
    for path in sorted(glob.glob(os.path.join(bag_dir, '*.mcap'))):
        with open(path, 'rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            for _, _, _, msg in reader.iter_decoded_messages(topics=['/' + topic.lstrip('/')]):
                stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                if hasattr(msg, 'names'):       # emobot_interfaces/InternalValues
                    values[round(stamp, 6)] = dict(zip(msg.names, msg.values))
                else:                           # emobot_interfaces/VirtualSensors
                    values[round(stamp, 6)] = {name: float(getattr(msg, name))
                                               for name in VIRTUAL_SENSORS}
    return values


def test_the_ivs_node_matches_ivs_replay_over_the_recorded_inputs(ros_env, tmp_path):
    bag = tmp_path / 'bag'
    run = subprocess.run([EMOBOT, 'run', '--duration', '60', '--speed', 'max', '--seed', '2',
                          '--bag', str(bag), '--run-dir', str(tmp_path / 'run'),
                          '--domain-id', ros_env['ROS_DOMAIN_ID']],
                         env=ros_env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    inputs = stamped_values(bag, TOPIC_VIRTUAL_STATE)
    outputs = stamped_values(bag, TOPIC_IVS_STATE)
    stamps = sorted(set(inputs) & set(outputs))
    assert len(stamps) > 0.9 * 60 * 20, f'only {len(stamps)} ticks recorded'
    # Replay from the first recorded tick without food, starting from the node's values there
    # (the recorder may have joined a few ticks after the start).
    start = next(i for i, t in enumerate(stamps) if inputs[t]['food'] == 0.0)
    stamps = stamps[start:]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    rows = ['t,' + ','.join(VIRTUAL_SENSORS)]
    rows += [f'{t!r},' + ','.join(str(int(inputs[t][name])) for name in VIRTUAL_SENSORS)
             for t in stamps]
    initial = [f'{name}_initial={outputs[stamps[0]][name]!r}' for name in INTERNAL_VALUES]
    replay = subprocess.run(
        [EMOBOT, 'exec', 'emobot_ivs', 'ivs_replay', *sum([['--set', s] for s in initial], [])],
        input='\n'.join(rows) + '\n', capture_output=True, text=True, timeout=120)
    assert replay.returncode == 0, replay.stderr
    lines = replay.stdout.strip().splitlines()
    header = lines[0].split(',')
    assert header == ['t', *INTERNAL_VALUES]
    assert len(lines) - 1 == len(stamps)
    worst = 0.0
    for t, line in zip(stamps, lines[1:]):
        replayed = dict(zip(header, map(float, line.split(','))))
        for name in INTERNAL_VALUES:
            worst = max(worst, abs(replayed[name] - outputs[t][name]))
    assert worst < 1e-6, f'the node and ivs_replay differ by up to {worst}'
    # The run must have exercised the IVS: the values moved away from their start.
    moved = {name: abs(outputs[stamps[-1]][name] - outputs[stamps[0]][name])
             for name in INTERNAL_VALUES}
    assert sum(change > 0.05 for change in moved.values()) >= 3, moved
