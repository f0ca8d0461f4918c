"""Equations (5)-(8) read as rates per second (READING-NOTES §2), values computed by hand."""
import pytest

from emobot_ivs import emotions


def test_fear_counts_fatigue_positive_homesickness_and_any_curiosity():
    # (5): dFe/dt = Fa/15 + (Ho+|Ho|)/20 + |Cu|/30 − dec
    # Fa=0.3, Ho=0.4, Cu=-0.6, dec=0.01: 0.02 + 0.04 + 0.02 − 0.01 = 0.07 /s; over 0.5 s: +0.035
    assert emotions.fear(0.1, 0.5, 0.3, 0.4, -0.6, decay=0.01) == pytest.approx(0.135)
    # negative homesickness does not count: (−0.4 + 0.4)/20 = 0
    assert emotions.fear(0.0, 1.0, 0.0, -0.4, 0.0) == 0.0


def test_anger_grows_with_hunger_and_falls_with_fatigue():
    # (6): dAn/dt = Hu/10 + Ho/35 + (Cu+|Cu|)/100 − Fa/30 − dec
    # Fa=0.6, Hu=0.5, Ho=0.7, Cu=0.5, dec=0.02: 0.05 + 0.02 + 0.01 − 0.02 − 0.02 = 0.04 /s; over 2 s: +0.08
    assert emotions.anger(0.0, 2.0, 0.6, 0.5, 0.7, 0.5, decay=0.02) == pytest.approx(0.08)
    # negative curiosity does not count
    assert emotions.anger(0.0, 1.0, 0.0, 0.0, 0.0, -0.5) == 0.0


def test_boredom_rises_when_drives_are_negative():
    # (7): dBo/dt = (−Hu − Ho − Cu − Fa)/30 − dec
    # drives −0.3, −0.3, −0.15, −0.15 → 0.9/30 = 0.03 /s, minus 0.01 decay
    assert emotions.boredom(0.0, 1.0, -0.15, -0.3, -0.3, -0.15, decay=0.01) == pytest.approx(0.02)
    assert emotions.boredom(0.0, 1.0, 0.3, 0.3, 0.3, 0.3) == pytest.approx(-0.04)


def test_happiness_falls_with_positive_drives_and_other_emotions():
    # (8): dHa/dt = −((Hu+|Hu|) + (Ho+|Ho|) + 2An + 2Fe)/40 − ((Cu+|Cu|) + (Fa+|Fa|) + 2Bo)/100 + dec
    # Fa=0.5, Hu=0.2, Ho=-0.4, Cu=0.25, Fe=0.1, An=0.3, Bo=-0.5, rise=0.05:
    # major = (0.4 + 0 + 0.6 + 0.2)/40 = 0.03; minor = (0.5 + 1.0 − 1.0)/100 = 0.005
    # rate = −0.03 − 0.005 + 0.05 = 0.015 /s; over 2 s: +0.03
    assert emotions.happiness(0.2, 2.0, 0.5, 0.2, -0.4, 0.25, 0.1, 0.3, -0.5, rise=0.05) == pytest.approx(0.23)


def test_emotions_scale_with_the_time_step():
    one = emotions.fear(0.0, 0.1, 0.3, 0.0, 0.0)
    assert emotions.fear(0.0, 0.2, 0.3, 0.0, 0.0) == pytest.approx(2 * one)
    assert one == pytest.approx(0.1 * 0.3 / 15)


def test_emotions_are_clamped_to_plus_minus_one():
    assert emotions.fear(0.99, 10.0, 1.0, 1.0, 1.0) == 1.0
    assert emotions.anger(-0.99, 10.0, 1.0, -1.0, -1.0, 0.0) == -1.0
    assert emotions.boredom(0.9, 100.0, -1.0, -1.0, -1.0, -1.0) == 1.0
    assert emotions.happiness(-0.9, 100.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0) == -1.0
    assert emotions.happiness(0.9, 100.0, 0.0, 0.0, 0.0, 0.0, -1.0, -1.0, -1.0) == 1.0
