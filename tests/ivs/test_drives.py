"""Equations (1)-(4) with the errata of paper-readings §1, against values computed by hand."""
import pytest

from emobot_ivs import drives


def test_fatigue_rises_while_active_and_falls_three_times_faster_at_rest():
    # (1): +Δt/120 s while Active, −Δt/40 s otherwise (printed: + for both)
    assert drives.fatigue(0.0, 12.0, True) == pytest.approx(0.1)
    assert drives.fatigue(0.0, 12.0, False) == pytest.approx(-0.3)
    assert drives.fatigue(0.5, 4.0, False, rise_time=10.0, fall_time=8.0) == pytest.approx(0.0)


def test_hunger_rises_in_time_and_food_edge_takes_two_thirds_once():
    # (2): +Δt/60 s·(1 − Food) − 2/3·[rising edge of Food]
    assert drives.hunger(0.0, 6.0, False, False) == pytest.approx(0.1)
    assert drives.hunger(0.9, 6.0, True, True) == pytest.approx(0.9 - 2.0 / 3.0)
    # while the light stays in view hunger neither rises nor falls again
    assert drives.hunger(0.25, 6.0, True, False) == 0.25


def test_homesickness_rises_away_from_home_and_falls_faster_at_home():
    # (3): +Δt/240 s·(1 − Home) − Δt/20 s·Home (printed with Home and Home−1 swapped)
    assert drives.homesickness(0.0, 24.0, False) == pytest.approx(0.1)
    assert drives.homesickness(0.5, 2.0, True) == pytest.approx(0.4)


def test_curiosity_rises_in_time_and_falls_fast_while_distracted():
    # (4): +Δt/60 s·(1 − Distr) − Δt/1 s·Distr (printed: + on the distraction term)
    assert drives.curiosity(0.0, 3.0, False) == pytest.approx(0.05)
    assert drives.curiosity(0.5, 0.2, True) == pytest.approx(0.3)


@pytest.mark.parametrize('step, expected', [
    (lambda: drives.fatigue(0.99, 10.0, True), 1.0),
    (lambda: drives.fatigue(-0.99, 10.0, False), -1.0),
    (lambda: drives.hunger(-0.5, 0.0, True, True), -1.0),
    (lambda: drives.hunger(0.999, 60.0, False, False), 1.0),
    (lambda: drives.homesickness(-0.9, 100.0, True), -1.0),
    (lambda: drives.curiosity(-0.5, 5.0, True), -1.0),
])
def test_drives_are_clamped_to_plus_minus_one(step, expected):
    assert step() == expected


def test_zero_time_step_changes_nothing_but_a_food_edge():
    assert drives.fatigue(0.3, 0.0, True) == 0.3
    assert drives.curiosity(0.3, 0.0, True) == 0.3
    assert drives.hunger(0.3, 0.0, True, True) == pytest.approx(0.3 - 2.0 / 3.0)
