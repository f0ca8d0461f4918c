"""The same seed gives the same trajectory through the real node graph (issue 3, time).

Two `--speed max` runs of the whole graph — separate processes over DDS — with
one seed must give identical ground-truth poses at every tick. That holds only
if the tick protocol is kept by every node (docs/interfaces.md), so this test
covers the graph, not the simulator alone.
"""
import math
import os
import subprocess

from nav_msgs.msg import Odometry

from emobot_common.ros.convert import stamp_to_sec, yaw_from_quaternion
from support.probe import TopicProbe

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')


def ground_truth_of_a_run(env, run_dir, seed):
    probe = TopicProbe(int(env['ROS_DOMAIN_ID']), {'ground_truth/odom': (Odometry, False)},
                       keep=('ground_truth/odom',))
    try:
        run = subprocess.Popen([EMOBOT, 'run', '--duration', '25', '--speed', 'max', '--seed', str(seed),
                                '--no-record', '--run-dir', str(run_dir), '--domain-id', env['ROS_DOMAIN_ID']],
                               env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        probe.spin_until(lambda: run.poll() is not None, timeout=300)
        _, err = run.communicate(timeout=60)
        probe.spin_until(lambda: False, timeout=0.5)
    finally:
        probe.close()
    assert run.returncode == 0, err
    poses = []
    for msg in probe.messages['ground_truth/odom']:
        pose = msg.pose.pose
        poses.append((stamp_to_sec(msg.header.stamp), pose.position.x, pose.position.y,
                      yaw_from_quaternion(pose.orientation)))
    return sorted(set(poses))


def test_one_seed_gives_one_trajectory(ros_env, tmp_path):
    first = ground_truth_of_a_run(ros_env, tmp_path / 'a', seed=5)
    second = ground_truth_of_a_run(ros_env, tmp_path / 'b', seed=5)
    assert len(first) >= 0.9 * 25 * 20, f'only {len(first)} ticks seen of {25 * 20}'
    travelled = sum(math.dist(a[1:3], b[1:3]) for a, b in zip(first, first[1:]))
    assert travelled > 1.0, f'the robot hardly moved ({travelled:.2f} m): nothing to compare'
    common = sorted(set(p[0] for p in first) & set(p[0] for p in second))
    assert len(common) >= 0.9 * len(first)
    by_time_a, by_time_b = {p[0]: p for p in first}, {p[0]: p for p in second}
    differing = [t for t in common if by_time_a[t] != by_time_b[t]]
    assert not differing, f'{len(differing)} ticks differ, the first at t={differing[0]:.2f} s'
