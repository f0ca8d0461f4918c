"""The node graph in lockstep drives exactly the path of the headless closed loop.

`scripts/emobot run --speed max` — six processes over DDS, recorded — and
emobot_experiments.closed_loop.ClosedLoop — the same cores called in one
process in the tick protocol's order — must give the same ground-truth pose at
every tick, to the last bit, for the same seed and world. The closed loop gets
each frame as the nodes receive it (`as_graph`: stamps through ROS stamps, the
ranges in float32); everything else the nodes pass on is float64 or exact. So
the test holds whatever the controller does, and fails as soon as any node
computes a tick from other inputs than the cores would (a lost, repeated or
mixed-up tick, a parameter that differs from the core's default).

With the closed loop's own determinism (tests/experiments/test_closed_loop.py) this is
the stronger form of "the same seed gives the same lockstep path": every run of the
graph equals one reference that a seed fixes.

The ground truth is read from the bag with the rosbags library, an independent
reader that decodes the graph's own emobot_interfaces messages from the
definitions the recorder stored (the selection is checked too).
"""
import math
import os
from pathlib import Path
import subprocess

from rosbags.highlevel import AnyReader

from emobot_common.ros.convert import quaternion_from_yaw, yaw_from_quaternion

from emobot_experiments.closed_loop import ClosedLoop
from emobot_selector.selector import Selector, SelectorConfig

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
DURATION = 30.0
SEED = 7
WORLD = 'default'


def recorded(bag):
    """[(stamp, x, y, yaw)] of ground_truth/odom, {stamp: chosen id} of selection, from the bag."""
    poses, selected = [], {}
    with AnyReader([Path(bag)]) as reader:
        connections = [c for c in reader.connections
                       if c.topic in ('/ground_truth/odom', '/selection')]
        for connection, _, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, connection.msgtype)
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            if connection.topic == '/selection':
                selected[round(stamp, 6)] = msg.behaviour
                continue
            pose = msg.pose.pose
            poses.append(
                (stamp, pose.position.x, pose.position.y, yaw_from_quaternion(pose.orientation)))
    return sorted(poses), selected


class _Quaternion:
    def __init__(self, yaw):
        self.x, self.y, self.z, self.w = quaternion_from_yaw(yaw)


def closed_loop_path(ticks):
    """[(stamp, x, y, yaw)] of the closed loop for ticks 0..ticks-1, the yaw through a quaternion
    as nav_msgs/Odometry carries it, and {stamp: behaviour}."""
    loop = ClosedLoop(Selector(SelectorConfig(), SEED), world=WORLD, seed=SEED, as_graph=True)
    path, chosen = [], {}
    for _ in range(ticks):
        x, y, yaw = loop.sim.pose
        path.append((loop.sim.time, x, y, yaw_from_quaternion(_Quaternion(yaw))))
        tick = loop.tick()
        chosen[round(tick.stamp, 6)] = tick.behaviour
    return path, chosen


def test_the_lockstep_graph_drives_the_closed_loops_path(ros_env, tmp_path):
    bag = tmp_path / 'bag'
    run = subprocess.run([EMOBOT, 'run', '--duration', f'{DURATION:g}', '--speed', 'max',
                          '--seed', str(SEED), '--world', WORLD, '--bag', str(bag),
                          '--run-dir', str(tmp_path / 'run'),
                          '--domain-id', ros_env['ROS_DOMAIN_ID']],
                         env=ros_env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    graph, selected = recorded(bag)
    ticks = round(DURATION * 20) + 1
    assert ([round(p[0], 6) for p in graph]
            == [round(k * 0.05, 6) for k in range(ticks)]), 'a tick is missing'
    reference, chosen = closed_loop_path(ticks)
    travelled = sum(math.dist(a[1:3], b[1:3]) for a, b in zip(reference, reference[1:]))
    assert travelled > 1.0, f'the robot hardly moved ({travelled:.2f} m): nothing to compare'
    assert len(set(chosen.values())) > 1, 'one behaviour all along: the selection is not exercised'
    differing = [(g, r) for g, r in zip(graph, reference) if g[1:] != r[1:]]
    assert not differing, (
        f'{len(differing)} of {ticks} poses differ, the first at t={differing[0][0][0]:.2f} s: '
        f'graph {differing[0][0][1:]}, closed loop {differing[0][1][1:]}')
    assert {t: b for t, b in selected.items() if t in chosen} == chosen
