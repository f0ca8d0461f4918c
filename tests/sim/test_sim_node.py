"""sim_node as a real process: lockstep, determinism, bad input, walls moved during a run."""
import math
import os
import subprocess
import time

import numpy as np
import pytest

from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world
from sim_controller import Controller

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM_NODE = os.path.join(ROOT, 'install', 'emobot_sim', 'lib', 'emobot_sim', 'sim_node')
TIMEOUT = 120.0       # wall seconds: generous, only against hangs


def start_sim(env, **params):
    args = [SIM_NODE, '--ros-args']
    for key, value in params.items():
        text = ('true' if value else 'false') if isinstance(value, bool) else str(value)
        args += ['-p', f'{key}:={text}']
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def run_to_end(controller, env, **params):
    """Start the sim with `params`, let `controller` answer it until the sim ends by itself
    (end_time), close the controller and return the sim's log; the sim must exit 0."""
    sim = start_sim(env, **params)
    try:
        controller.spin_until(lambda: sim.poll() is not None, TIMEOUT)
        code, log = finish(sim)
    finally:
        controller.close()
    assert code == 0, log
    return log


def finish(proc, timeout=TIMEOUT):
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f'sim_node did not end by itself:\n{err}')
    return proc.returncode, out + err


def wander(frame):
    """A deterministic policy of the sensor frame: curve away from what the front sees."""
    front = min(frame.ranges[[0, 1, 2, 16, 17]])
    return (0.05, 1.2) if front < 0.45 else (0.2, 0.4 * math.sin(frame.stamp))


def run_lockstep(env, seed, end_time, policy=wander, stamped=True, world='default', **params):
    controller = Controller(int(env['ROS_DOMAIN_ID']), policy, stamped=stamped)
    sim = start_sim(env, lockstep=True, seed=seed, end_time=end_time, world=world, stamped=stamped,
                    **params)
    try:
        controller.spin_until(lambda: sim.poll() is not None, TIMEOUT)
        code, log = finish(sim)
        controller.spin_until(lambda: False, 0.3)
    finally:
        controller.close()
    assert code == 0, log
    return controller, log


def test_lockstep_loses_no_tick_and_one_seed_gives_one_trajectory(ros_env):
    end_time = 6.0
    first, log = run_lockstep(ros_env, seed=4, end_time=end_time)
    assert 'end_time 6 s reached' in log
    ticks = int(round(end_time * 20)) + 1
    # every tick, in order
    assert sorted(first.truth) == pytest.approx([k * 0.05 for k in range(ticks)])
    stamps = [f.stamp for f in first.frames]
    assert sorted(set(stamps)) == pytest.approx([k * 0.05 for k in range(ticks)])
    assert sorted(set(first.clock)) == pytest.approx([k * 0.05 for k in range(ticks)])
    range_msg, odom, light, truth = (first.last[t] for t in ('ir/range_00', 'odom', 'light/right',
                                                             'ground_truth/odom'))
    assert ((range_msg.header.frame_id, range_msg.radiation_type)
            == ('ir_00_link', range_msg.INFRARED))
    assert (range_msg.min_range, range_msg.max_range) == (pytest.approx(0.10), pytest.approx(0.80))
    assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_link')
    assert (truth.header.frame_id, truth.child_frame_id) == ('world', 'base_link')
    assert light.header.frame_id == 'light_right_link' and light.illuminance >= 20.0 * 0.95
    second, _ = run_lockstep(ros_env, seed=4, end_time=end_time)
    assert second.truth == first.truth
    path = np.array([first.truth[t][:2] for t in sorted(first.truth)])
    # it moved: there was something to compare
    assert np.sum(np.hypot(*np.diff(path, axis=0).T)) > 0.8

    # The node steps the same core: in-process, with the same seed and policy, the same poses.
    assert_core_gives(first.truth, seed=4, ticks=ticks)


def assert_core_gives(truth, seed, ticks, policy=wander):
    """The node steps the same core: in-process, with the same seed and policy, the same poses."""
    by_tick = {round(t * 20): pose[:3] for t, pose in truth.items()}
    core = Simulator(load_world('default'), seed=seed)
    frame = core.observe()
    for k in range(ticks):
        assert by_tick[k] == pytest.approx(core.pose, abs=1e-9), f'tick {k}'
        # as sensor_msgs/Range carries them
        frame.ranges = frame.ranges.astype(np.float32).astype(float)
        frame = core.step(*policy(frame))


def test_a_late_answer_repeats_the_tick_and_its_duplicate_is_not_taken_for_the_next(ros_env):
    """The controller takes longer than lockstep_timeout over tick 10: the node publishes
    tick 10 again, the controller answers it twice (late, then from its cache), and the
    node must step once, so the run still equals the core's: the second answer carries the
    stamp of tick 10, not of the tick it would otherwise be taken for."""
    slow = {'done': False}

    def policy(frame):
        if round(frame.stamp * 20) == 10 and not slow['done']:
            slow['done'] = True
            time.sleep(0.8)              # provokes the timeout (0.3 s); not a wait for a result
        return wander(frame)

    controller, log = run_lockstep(ros_env, seed=2, end_time=2.0, policy=policy,
                                   lockstep_timeout=0.3)
    assert 'no cmd_vel for t=0.500 s within 0.3 s: publishing the tick again' in log
    assert sorted(controller.truth) == pytest.approx([k * 0.05 for k in range(41)])
    assert_core_gives(controller.truth, seed=2, ticks=41)


def test_bad_cmd_vel_is_ignored_then_the_robot_stops_after_the_timeout(ros_env):
    """Valid 0.2 m/s until t = 0.45 s, then NaN, inf and absurd answers: the robot holds
    0.2 m/s until the last valid command is 0.5 s old, then stops."""
    bad = [(math.nan, 0.0), (0.1, math.inf), (1e6, 0.0), (0.0, -math.inf)]

    def policy(frame):
        k = int(round(frame.stamp * 20))
        return (0.2, 0.0) if k < 10 else bad[(k - 10) % len(bad)]
    controller, log = run_lockstep(ros_env, seed=1, end_time=2.0, policy=policy, world='open_room')
    speed = {round(t, 3): v[3] for t, v in controller.truth.items()}
    assert speed[0.8] == pytest.approx(0.2, abs=0.01)             # holding the last valid command
    assert speed[1.5] == pytest.approx(0.0, abs=0.01)             # stopped after cmd_timeout
    warnings = [line for line in log.splitlines() if 'cmd_vel ignored' in line]
    assert warnings and len(warnings) < 10                        # throttled: 30 bad commands came
    assert 'not finite' in warnings[0]


def test_a_malformed_world_file_stops_the_node_naming_file_and_field(ros_env, tmp_path):
    bad = tmp_path / 'broken.yaml'
    with open(load_world('open_room').source) as stream:
        bad.write_text(stream.read().replace('rx: 0.35', 'rx: -0.35'))
    code, log = finish(start_sim(ros_env, world=str(bad)))
    assert code == 1
    assert f'{bad}: home.rx: -0.35 out of range' in log
    assert 'Traceback' not in log


@pytest.mark.parametrize('params, message', [
    ({'world': 'nowhere'}, "unknown world 'nowhere'"),
    ({'physics_rate': 30.0}, 'physics_rate (30.0) must be a whole multiple of sensor_rate (20.0)'),
    ({'cmd_timeout': -1.0}, "parameter 'cmd_timeout'"),
    ({'lockstep': True, 'stamped': False}, 'lockstep needs stamped:=true'),
])
def test_bad_parameters_stop_the_node_with_one_line(ros_env, params, message):
    code, log = finish(start_sim(ros_env, **params))
    assert code == 1
    assert message in log
    assert 'Traceback' not in log


def test_walls_move_and_vanish_during_a_run_through_parameters(ros_env):
    """In the open room the robot faces the pillar 0.565 m ahead; removing it (a parameter)
    clears the front ranger and the markers; a bad offset is refused."""
    def policy(frame):
        return (0.0, 0.0)
    controller = Controller(int(ros_env['ROS_DOMAIN_ID']), policy)
    sim = start_sim(ros_env, lockstep=True, world='open_room', end_time=60.0, marker_rate=20.0)
    try:
        assert controller.spin_until(lambda: len(controller.frames) > 3, TIMEOUT)
        assert controller.frames[-1].ranges[0] == pytest.approx(0.565, abs=0.05)
        refused = controller.set_parameter('walls.pillar.offset', [math.nan, 0.0, 0.0])
        assert not refused.successful and 'finite' in refused.reason
        assert controller.set_parameter('walls.pillar.offset', [0.15, 0.0, 0.0]).successful
        count = len(controller.frames)
        assert controller.spin_until(lambda: len(controller.frames) > count + 3, TIMEOUT)
        # pushed 0.15 m away
        assert controller.frames[-1].ranges[0] == pytest.approx(0.715, abs=0.08)
        assert controller.set_parameter('walls.pillar.present', False).successful
        count = len(controller.frames)
        assert controller.spin_until(lambda: len(controller.frames) > count + 3, TIMEOUT)
        assert controller.frames[-1].ranges[0] == math.inf
        walls = [m for m in controller.markers[-1].markers if m.ns == 'walls']
        assert [m.text for m in walls] == ['outer']
        assert any(m.ns == 'beams' for m in controller.markers[-1].markers)
        assert controller.contacts[-1] == {'count': 0.0, 'in_contact': 0.0}
    finally:
        sim.send_signal(2)
        code, log = finish(sim)
        controller.close()
    assert code == 0, log


def test_real_time_mode_runs_on_without_answers_and_stops_a_silent_controller(ros_env):
    """At speed x2 the node does not wait: a controller that answers only the first ticks
    makes the robot drive, then stop once the last command is cmd_timeout old. The
    controller sends plain Twist, as a third-party teleop tool would (stamped:=false)."""
    answered = []

    def policy(frame):
        if len(answered) >= 10:
            return None
        answered.append(frame.stamp)
        return (0.2, 0.0)
    controller = Controller(int(ros_env['ROS_DOMAIN_ID']), policy, stamped=False)
    run_to_end(controller, ros_env, speed=2.0, end_time=8.0, stamped=False)
    assert len(answered) == 10
    speeds = [controller.truth[t][3] for t in sorted(controller.truth)]
    assert max(speeds) > 0.05
    assert speeds[-1] == pytest.approx(0.0, abs=1e-3)
    last_answer = answered[-1]
    moving = [t for t in sorted(controller.truth) if controller.truth[t][3] > 0.01]
    assert moving[-1] <= last_answer + 0.5 + 0.3  # within cmd_timeout (+ deceleration and latency)
