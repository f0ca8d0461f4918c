"""Skid-steer kinematics and encoder odometry."""
import math

import pytest

from emobot_common.drive import track_speeds

from emobot_driver.kinematics import EncoderOdometry, wrap_delta

CPM = 2000.0
WIDTH = 0.30


def test_track_speeds_of_the_nominal_motions():
    assert track_speeds(0.2, 0.0, WIDTH, 0.3) == (0.2, 0.2)
    left, right = track_speeds(0.0, math.radians(96), WIDTH, 0.3)
    assert right == pytest.approx(-left) == pytest.approx(math.radians(96) * WIDTH / 2)


def test_a_saturated_command_keeps_its_curvature():
    left, right = track_speeds(0.4, 1.0, WIDTH, 0.3)
    assert max(abs(left), abs(right)) == pytest.approx(0.3)
    v, omega = (left + right) / 2, (right - left) / WIDTH
    assert omega / v == pytest.approx(1.0 / 0.4)


def test_a_command_beyond_the_nominal_limits_is_clipped_first():
    left, right = track_speeds(0.5, -5.0, WIDTH, 0.3, max_speed=0.2,
                               max_turn_rate=math.radians(96))
    assert (left + right) / 2 <= 0.2 + 1e-12
    assert (right - left) / WIDTH >= -math.radians(96) - 1e-12
    assert max(abs(left), abs(right)) == pytest.approx(0.3)


def test_wrap_delta_across_the_int32_edge():
    assert wrap_delta(-2**31 + 5, 2**31 - 5, 2**32) == 10
    assert wrap_delta(3, 10, 2**32) == -7


def drive(odom, left_m, right_m, steps, start=(0, 0, 0), dt_ms=50):
    """`steps` frames of (left_m, right_m) metres each; the receiver clock follows the board's."""
    el, er, t = start
    for _ in range(steps):
        el, er, t = el + left_m * CPM, er + right_m * CPM, t + dt_ms
        state = odom.update(int(round(el)), int(round(er)), t, t / 1000.0)
    return state, (el, er, t)


def started():
    odom = EncoderOdometry(CPM, WIDTH)
    odom.update(0, 0, 0, 0.0)
    return odom


def test_straight_line_and_speed():
    state, _ = drive(started(), 0.01, 0.01, 100)
    assert (state.x, state.y, state.yaw) == pytest.approx((1.0, 0.0, 0.0), abs=1e-9)
    assert state.v == pytest.approx(0.2) and state.omega == pytest.approx(0.0)


def test_a_full_circle_comes_back_to_the_start():
    radius = 0.5
    # Circle of radius 0.5 m at 0.2 m/s: 2*pi*r / (0.2 * 0.05) steps.
    steps = int(round(2 * math.pi * radius / 0.01))
    omega_step = 0.01 / radius
    left, right = 0.01 - omega_step * WIDTH / 2, 0.01 + omega_step * WIDTH / 2
    state, _ = drive(started(), left, right, steps)
    assert math.hypot(state.x, state.y) < 0.01
    assert state.omega == pytest.approx(0.2 / radius, rel=1e-2)


def test_counter_wrap_does_not_jump():
    odom = EncoderOdometry(CPM, WIDTH)
    odom.update(2**31 - 10, 2**31 - 10, 2**32 - 20, 0.0)
    # +20 counts each, the clock wrapped too
    state = odom.update(-2**31 + 10, -2**31 + 10, 30, 0.05)
    assert state.x == pytest.approx(20 / CPM) and state.v == pytest.approx(0.2)
    assert odom.restarts == 0


def test_a_lost_frame_or_an_outage_loses_no_distance():
    odom = started()
    _, (el, er, t) = drive(odom, 0.01, 0.01, 10)              # x = 0.1 m at t = 0.5 s
    # Three seconds without frames (cable out), the robot coasted 5 cm meanwhile.
    state = odom.update(int(el + 0.05 * CPM), int(er + 0.05 * CPM), t + 3000, t / 1000.0 + 3.2)
    assert state.x == pytest.approx(0.15) and odom.restarts == 0


def test_a_board_restart_counts_from_zero_instead_of_jumping():
    odom = started()
    _, (_, _, t) = drive(odom, 0.01, 0.01, 40)                # x = 0.4 m, board at t = 2 s
    # Restarted in a connected session: the clock ran back; 10 counts since the restart.
    state = odom.update(10, 10, 20, t / 1000.0 + 0.05)
    assert state.x == pytest.approx(0.405) and state.v == pytest.approx(0.005 / 0.020)
    state = odom.update(30, 30, 70, t / 1000.0 + 0.10)
    assert state.x == pytest.approx(0.415)
    # Restarted during a 10 s outage: its clock says 1 s, the receiver's 10 s.
    state = odom.update(200, 200, 1000, t / 1000.0 + 10.1)
    assert state.x == pytest.approx(0.515)
    assert odom.restarts == 2


def test_receipt_delays_on_a_loaded_host_are_not_restarts():
    odom = started()
    odom.update(20, 20, 50, 0.40)       # read 0.35 s late
    state = odom.update(40, 40, 100, 0.41)
    assert state.x == pytest.approx(0.02) and odom.restarts == odom.resyncs == 0


def test_a_stalled_host_resyncs_without_a_jump():
    odom = started()
    _, (el, er, t) = drive(odom, 0.01, 0.01, 100)              # x = 1 m, board clock 5 s
    # The host froze for 2 s; the next frame it reads is the one right after the last.
    state = odom.update(int(el + 20), int(er + 20), t + 50, t / 1000.0 + 2.0)
    assert state.x == pytest.approx(1.0)                        # that frame's 1 cm is given up
    assert (odom.restarts, odom.resyncs) == (0, 1)
    state = odom.update(int(el + 40), int(er + 40), t + 100, t / 1000.0 + 2.01)
    assert state.x == pytest.approx(1.01)
