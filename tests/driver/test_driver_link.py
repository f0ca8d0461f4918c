"""The link state machine (back-off) and the motor command watchdog."""
import pytest

from emobot_driver.link import LinkMonitor, LinkState


def test_first_open_is_immediate_and_failures_back_off_to_the_cap():
    link = LinkMonitor(0.5, 0.25, 2.0)
    assert link.state == LinkState.RETRYING and link.due(0.0)
    waits, now = [], 0.0
    for _ in range(6):
        link.failed(now, 'no such device')
        waits.append(link.next_attempt() - now)
        assert not link.due(now)
        now = link.next_attempt()
        assert link.due(now)
    assert waits == [0.25, 0.5, 1.0, 2.0, 2.0, 2.0]
    assert link.failed_attempts == 6 and link.losses == 0 and link.last_error == 'no such device'


def test_the_first_frame_connects_and_silence_loses_the_link():
    link = LinkMonitor(0.5, 0.25, 2.0)
    link.opened(0.0)
    assert link.state == LinkState.RETRYING and not link.due(0.0)   # open is not connected
    link.received(0.1)
    assert link.state == LinkState.CONNECTED and link.connections == 1
    assert not link.timed_out(0.6)
    assert link.timed_out(0.61)
    link.failed(0.61, 'silent')
    assert link.state == LinkState.LOST and link.losses == 1 and not link.port_open
    assert link.next_attempt() == pytest.approx(0.86)


def test_a_port_that_opens_but_stays_silent_keeps_backing_off():
    link = LinkMonitor(0.5, 0.25, 2.0)
    link.opened(0.0)
    link.received(0.0)
    link.failed(1.0, 'read failed')                 # lost: waits 0.25
    for expected in (0.5, 1.0, 2.0):                # reopened, silent: retrying, longer each time
        now = link.next_attempt()
        link.opened(now)
        assert link.timed_out(now + 0.51)
        link.failed(now + 0.51, 'silent')
        assert link.state == LinkState.RETRYING
        assert link.next_attempt() - (now + 0.51) == pytest.approx(expected)
    link.opened(link.next_attempt())
    link.received(link.next_attempt() + 0.1)
    assert link.state == LinkState.CONNECTED and link.backoff == 0.25 and link.connections == 2
    assert (link.losses, link.failed_attempts) == (1, 3)


def test_bad_back_off_bounds_are_refused():
    with pytest.raises(ValueError, match='back-off'):
        LinkMonitor(0.5, 2.0, 1.0)



def test_the_default_timeout_keeps_a_link_of_late_or_lost_board_heartbeats():
    """A board that only heartbeats (every 0.5 s): late by 1 %, once a heartbeat lost, the link
    holds. With link_timeout 0.5 s a heartbeat 1 % late dropped it."""
    from emobot_driver.link import DEFAULT_LINK_TIMEOUT
    from emobot_driver.protocol import BOARD_HEARTBEAT_PERIOD
    link = LinkMonitor(DEFAULT_LINK_TIMEOUT, 0.25, 2.0)
    link.opened(0.0)
    beats = [0.1 + i * BOARD_HEARTBEAT_PERIOD * 1.01 for i in range(20)]
    del beats[7]                                        # one lost on the way
    now = 0.0
    for beat in beats:
        while now < beat:
            assert not link.timed_out(now), f'link dropped at {now:.2f} s'
            now = round(now + 0.01, 6)
        link.received(beat)
    assert link.state == LinkState.CONNECTED and link.losses == 0
    # a silent board is still noticed
    assert link.timed_out(beats[-1] + DEFAULT_LINK_TIMEOUT + 0.01)
