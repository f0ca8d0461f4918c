"""driver_node against the emulated board, through a real pty, as a real process."""
import math
import random
import time

import numpy as np
import pytest

from emobot_common.contract import NUM_IR, ir_frame

from emobot_driver import protocol

FAST_DIAG = {'diagnostics_period': 0.2}


def distance(a, b):
    return math.hypot(a[0] - b[0], a[1] - b[1])


def test_one_tick_per_frame_on_the_contract_topics(board, start_driver, probe):
    driver = start_driver(board.path, **FAST_DIAG)
    probe.spin_until(lambda: len(probe.frames) >= 10 and probe.diag().get('state') == 'connected',
                     'ten complete sensor ticks')
    assert 'driver' in probe.node.get_node_names()             # the name in docs/interfaces.md
    stamps = [f.stamp for f in probe.frames]
    assert stamps == sorted(set(stamps))                        # one tick per stamp, in order
    frame = probe.frames[-1]
    # The rear rangers (heading 180 deg) see the wall 0.285 m behind; the front ones nothing
    # (REP 117).
    assert frame.ranges[9] == pytest.approx((0.5 - 0.225 * math.cos(0.2)) / math.cos(0.2),
                                            abs=0.01)
    assert frame.ranges[0] == math.inf
    assert frame.light_ceiling == pytest.approx(400.0)         # the emulator's home light, gain 1
    assert (frame.x, frame.y, frame.yaw) == (0.0, 0.0, 0.0)    # standing still
    msg = probe.range_msgs[-1]
    assert (msg.header.frame_id, msg.radiation_type, msg.min_range, msg.max_range) == \
        (ir_frame(9), msg.INFRARED, pytest.approx(0.10), pytest.approx(0.80))
    odom = probe.odom[-1]
    assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_link')
    assert len(frame.ranges) == NUM_IR
    probe.spin_until(lambda: board.driving() != (0.0, 0.0), 'the motors to run',
                     every=lambda: probe.send(0.1, 0))
    assert driver.stop() == 0                                  # SIGINT: clean exit
    assert board.motor_log[-1][2:] == (0, 0)                   # and the motors stopped on exit


def drive_arc(board, probe, metres):
    """Drive an arc until the board's true pose is `metres` further from the start."""
    goal = math.hypot(*board.pose_from_start()[:2]) + metres
    probe.spin_until(lambda: math.hypot(*board.pose_from_start()[:2]) >= goal,
                     f'the robot to drive {metres} m', every=lambda: probe.send(0.15, 0.4))


def stopped_poses(board, probe):
    """Stop, wait for fresh odometry; (odometry pose, true pose) relative to the start."""
    probe.spin_until(lambda: board.driving() == (0.0, 0.0), 'the robot to stop',
                     every=lambda: probe.send(0, 0))
    seen = len(probe.frames)
    probe.spin_until(lambda: len(probe.frames) >= seen + 5, 'odometry after the stop')
    frame = probe.frames[-1]
    return (frame.x, frame.y, frame.yaw), board.pose_from_start()


def test_the_robot_moves_and_odometry_matches_the_board_pose(board, start_driver, probe):
    start_driver(board.path)
    probe.spin_until(lambda: len(probe.frames) >= 3, 'the first ticks')
    drive_arc(board, probe, 0.5)
    odom, truth = stopped_poses(board, probe)
    assert math.hypot(truth[0], truth[1]) >= 0.5 and abs(truth[2]) > 0.5  # it really drove an arc
    # Encoder noise is 1 % of each 5 ms track increment, independent: over this 0.5 m arc its
    # random walk is about 1 mrad of yaw (1 sigma), and a count is 0.5 mm. Measured: 0.3-0.4 mm and
    # 1-2 mrad. The bounds are 5 sigma and more; a track width 10 % off gives 34 mm and fails.
    assert distance(odom, truth) < 0.01
    assert abs(odom[2] - truth[2]) < 0.01


def test_the_command_timeout_stops_the_motors(board, start_driver, probe):
    start_driver(board.path, cmd_timeout=0.5, **FAST_DIAG)
    probe.spin_until(lambda: board.driving() != (0.0, 0.0), 'the motors to run',
                     every=lambda: probe.send(0.1, 0))
    probe.send(0.1, 0)
    last_cmd = time.monotonic()
    mark = len(board.motor_log)
    probe.spin_until(lambda: board.driving() == (0.0, 0.0), 'the motors to stop')
    probe.spin_until(lambda: int(probe.diag().get('cmd_timeouts', 0)) >= 1,
                     'cmd_timeouts in /diagnostics')
    log = board.motors_since(mark)
    first_zero = next(entry for entry in log if entry[2:] == (0, 0))
    assert probe.diag()['link_losses'] == '0'                  # (a reconnect would also send zero)
    assert first_zero[0] - last_cmd >= 0.5                     # not before the timeout
    assert board.watchdog_stops == 0                           # the driver's stop, not the board's
    # The driver keeps commanding zero (the board's keep-alive), it does not just fall silent.
    mark = len(board.motor_log)
    probe.spin_until(lambda: len(board.motors_since(mark)) >= 5, 'more motor commands')
    assert all(entry[2:] == (0, 0) for entry in board.motors_since(mark))
    assert probe.diag()['cmd_timeouts'] == '1'
    # A non-finite command is no valid command: rejected, counted, the motors stay stopped.
    mark = len(board.motor_log)
    probe.spin_until(lambda: int(probe.diag().get('cmd_rejected', 0)) >= 3,
                     'cmd_rejected in /diagnostics', every=lambda: probe.send(float('nan'), 0.0))
    assert all(entry[2:] == (0, 0) for entry in board.motors_since(mark))


def test_plain_twist_commands_drive_when_stamped_is_false(board, start_driver, twist_probe):
    start_driver(board.path, stamped='false')
    twist_probe.spin_until(lambda: board.driving() != (0.0, 0.0),
                           'the motors to run on plain Twist',
                           every=lambda: twist_probe.send(0.1, 0.0))
    left, right = board.driving()
    assert left == right == 0.1


def test_unplug_and_replug_mid_run_the_node_recovers(board, start_driver, probe):
    driver = start_driver(board.path, **FAST_DIAG)
    moving = lambda: probe.send(0.1, 0.2)   # noqa: E731
    probe.spin_until(lambda: board.driving() != (0.0, 0.0), 'the motors to run', every=moving)
    board.unplug()
    probe.spin_until(lambda: (probe.diag().get('state') == 'retrying'
                              and int(probe.diag()['failed_attempts']) >= 2),
                     'the driver to retry', every=moving)
    assert 'open' in probe.diag()['last_error']
    assert probe.diag()['link_losses'] == '1'
    ticks = len(probe.frames)
    board.replug()
    probe.spin_until(
        lambda: probe.diag().get('state') == 'connected' and len(probe.frames) > ticks + 5,
        'ticks after the replug', every=moving)
    assert driver.proc.poll() is None                          # the same process all along
    after = [entry for entry in board.motor_log if entry[1] == 1]
    assert after[0][2:] == (0, 0)                              # stopped at first on the new link
    probe.spin_until(lambda: board.driving() != (0.0, 0.0), 'the motors to run again',
                     every=moving)
    assert probe.diag()['reconnects'] == '1'
    # The counters went on while the cable was out (the robot coasted until the board's
    # watchdog stopped it), so odometry still matches the true pose. On a loaded host a
    # late burst of frames makes the odometry give up one frame's motion (`odom_resyncs`,
    # docs/driver.md), at most 0.1 m/s and 0.2 rad/s over one 50 ms frame.
    odom, truth = stopped_poses(board, probe)
    resyncs = int(probe.diag()['odom_resyncs'])
    assert distance(odom, truth) < 0.01 + resyncs * 0.1 * 0.06
    assert abs(odom[2] - truth[2]) < 0.01 + resyncs * 0.2 * 0.06
    assert board.watchdog_stops >= 1 and probe.diag()['board_restarts'] == '0'


def test_a_board_restart_does_not_make_odometry_jump(board, start_driver, probe):
    start_driver(board.path, **FAST_DIAG)
    probe.spin_until(lambda: len(probe.frames) >= 3, 'the first ticks')
    drive_arc(board, probe, 0.3)
    board.reset()  # counters back to zero: a naive difference jumps by -0.3 m
    drive_arc(board, probe, 0.2)
    odom, truth = stopped_poses(board, probe)
    assert distance(odom, truth) < 0.01 and abs(odom[2] - truth[2]) < 0.01
    probe.spin_until(lambda: probe.diag().get('board_restarts') == '1',
                     'the restart in /diagnostics')


def test_a_stalled_board_loses_the_link_and_it_comes_back(board, start_driver, probe):
    driver = start_driver(board.path, link_timeout=0.5, **FAST_DIAG)
    probe.spin_until(lambda: probe.diag().get('state') == 'connected', 'the link')
    board.stall(True)
    probe.spin_until(lambda: probe.diag().get('state') in ('lost', 'retrying'),
                     'the link to be lost')
    assert 'link lost (no valid frame for 0.5 s)' in driver.log()
    board.stall(False)
    ticks = len(probe.frames)
    probe.spin_until(
        lambda: probe.diag().get('state') == 'connected' and len(probe.frames) > ticks,
        'the link to come back')


def test_garbage_and_bad_frames_are_counted_and_dropped(board, start_driver, probe):
    start_driver(board.path, **FAST_DIAG)
    probe.spin_until(lambda: probe.diag().get('state') == 'connected' and len(probe.frames) >= 3,
                     'the link')
    # Marker frames read 0.15 m on every ranger; the room shows nothing of the kind, so a marker
    # published would be seen. Raw 338 = 0x0152 and the garbage hold no 0xAA: no false sync.
    marker = int(round(1.65 / 5.0 * 1023))
    rng = random.Random(2)
    garbage = bytes(rng.choice([b for b in range(256) if b != 0xAA]) for _ in range(200))
    first = len(probe.frames)
    board.inject_garbage(garbage)
    for _ in range(5):
        board.inject_bad_checksum(board.marker_packet(marker))
    for _ in range(3):
        board.inject_short(board.marker_packet(marker), keep=30)
    board.inject_wrong_length()
    board.inject_garbage(protocol.encode_error(protocol.ErrorReport(2, 'over-current left')))
    probe.spin_until(
        lambda: int(probe.diag().get('frames_dropped', 0)) >= 9 and len(probe.frames) > first + 10,
        'the bad frames to be counted')
    diag = probe.diag()
    assert int(diag['bad_checksum']) == 8                      # 5 corrupt + 3 cut short
    assert int(diag['bad_header']) == 1                        # the wrong length
    assert int(diag['garbage_bytes']) >= len(garbage)
    assert diag['frames_missed'] == '0'                        # no good frame was swallowed
    assert (diag['board_errors'] == '1'
            and diag['last_error'] == 'board: motor_fault over-current left')
    published = probe.frames[first:]
    assert all(f.ranges[0] == math.inf and abs(f.ranges[9] - 0.15) > 0.05 for f in published)


@pytest.mark.parametrize('params, message', [
    ({'calibration_file': '/nonexistent/cal.yaml'}, '/nonexistent/cal.yaml: cannot read'),
    ({'use_sim_time': 'true'}, 'use_sim_time must be false'),
    ({'cmd_timeout': '-1.0'}, "parameter 'cmd_timeout'"),
])
def test_bad_configuration_stops_with_one_line(start_driver, tmp_path, params, message):
    driver = start_driver(str(tmp_path / 'tty'), **params)
    assert driver.proc.wait(timeout=30) == 1
    lines = [line for line in driver.log().splitlines() if 'error' in line]
    assert len(lines) == 1 and message in lines[0], driver.log()


def test_the_bundle_and_the_standard_topics_agree(board, start_driver, probe):
    """The bundle (the probe's reader) and the 21 standard topics give one SensorFrame a tick."""
    from emobot_common.ros.sensors import SensorSubscriber
    by_topics = {}
    SensorSubscriber(probe.node, lambda f: by_topics.__setitem__(f.stamp, f), source='topics')
    start_driver(board.path)
    common = lambda: sorted(set(f.stamp for f in probe.frames) & set(by_topics))     # noqa: E731
    probe.spin_until(lambda: len(common()) >= 10, 'ten ticks read both ways',
                     every=lambda: probe.send(0.1, 0.3))
    bundled = {f.stamp: f for f in probe.frames}
    for stamp in common():
        a, b = bundled[stamp], by_topics[stamp]
        assert np.array_equal(a.ranges, b.ranges, equal_nan=True), stamp
        assert (a.light_right, a.light_ceiling, a.x, a.y, a.v, a.omega) == \
            (b.light_right, b.light_ceiling, b.x, b.y, b.v, b.omega), stamp
        assert math.isclose(a.yaw, b.yaw, abs_tol=1e-12), stamp  # the topics carry a quaternion
