"""The console status line of `scripts/emobot run` without ROS: what it says, when, how written."""
from emobot_common import contract

from emobot_bringup.status_line import (
    CLEAR_TO_END,
    LINE_PERIOD,
    TTY_PERIOD,
    Snapshot,
    SpeedMeter,
    StatusLine,
    bag_bytes,
    format_status,
)

VALUES = tuple(zip(contract.INTERNAL_VALUES, (0.12, -0.5, 0.333, -0.1, 0.0, 0.1, -0.2, 1.0)))
BOX = (('fatigue', 'H'), ('hunger', 'vL'), ('homesickness', 'L'), ('curiosity', 'vH'))


def test_the_line_says_time_speed_behaviour_box_drives_emotions_and_bag_size():
    line = format_status(Snapshot(time=61.25, speed=15.34, behaviour='wall_follow_right', box=BOX,
                                  values=VALUES, bag_bytes=3_140_000))
    assert line == (
        't 61.2 s  x15.3  wall_follow_right  box fa:H hu:vL ho:L cu:vH  '
        'fa +0.12 hu -0.50 ho +0.33 cu -0.10 fe +0.00 an +0.10 bo -0.20 ha +1.00  bag 3.1 MB')


def test_what_is_not_known_yet_is_a_dash_and_no_bag_no_size():
    assert format_status(Snapshot()) == 't -  x-  -  box -  -'
    assert format_status(Snapshot(bag_bytes=999)).endswith('bag 999 B')
    assert format_status(Snapshot(bag_bytes=12_345)).endswith('bag 12.3 kB')
    assert format_status(Snapshot(bag_bytes=2 * 10**12)).endswith('bag 2000.0 GB')


def test_on_a_narrow_terminal_the_line_is_cut_so_that_it_never_wraps():
    line = format_status(Snapshot(time=1.0, values=VALUES), width=30)
    assert len(line) == 29 and line.startswith('t 1.0 s')


def test_the_speed_is_tick_time_over_wall_time_over_the_last_window():
    meter = SpeedMeter(window=5.0)
    assert meter.add(100.0, 0.0) is None
    assert meter.add(101.0, 2.0) == 2.0
    for k in range(2, 11):
        speed = meter.add(100.0 + k, 2.0 + (k - 1) * 10.0)       # 10x from the second second on
    assert speed == 10.0


def test_the_speed_starts_again_when_time_goes_back():
    meter = SpeedMeter()
    meter.add(0.0, 50.0)
    meter.add(1.0, 60.0)
    assert meter.add(2.0, 0.0) is None and meter.add(3.0, 1.0) == 1.0


def test_on_a_terminal_the_line_is_redrawn_in_place_and_ended_once():
    line = StatusLine(tty=True)
    assert line.due(0.0) and not line.due(TTY_PERIOD / 2) and line.due(TTY_PERIOD)
    assert line.render('a') == '\ra' + CLEAR_TO_END
    assert line.finish() == '\n' and line.finish() == ''


def test_elsewhere_it_is_a_full_line_every_few_seconds():
    line = StatusLine(tty=False)
    assert line.due(0.0) and not line.due(LINE_PERIOD - 0.1) and line.due(LINE_PERIOD)
    assert line.render('a') == 'a\n' and line.finish() == ''


def test_the_bag_size_is_the_size_of_its_files(tmp_path):
    assert bag_bytes(str(tmp_path / 'not yet')) == 0
    (tmp_path / 'bag_0.mcap').write_bytes(b'x' * 1000)
    (tmp_path / 'metadata.yaml').write_bytes(b'y' * 24)
    assert bag_bytes(str(tmp_path)) == 1024
