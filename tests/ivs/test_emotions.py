"""Equations (5)-(8) read as rates per second (paper-readings §2), values computed by hand."""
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
    # Fa=0.6, Hu=0.5, Ho=0.7, Cu=0.5, dec=0.02: 0.05 + 0.02 + 0.01 − 0.02 − 0.02 = 0.04 /s;
    # over 2 s: +0.08
    assert emotions.anger(0.0, 2.0, 0.6, 0.5, 0.7, 0.5, decay=0.02) == pytest.approx(0.08)
    # negative curiosity does not count
    assert emotions.anger(0.0, 1.0, 0.0, 0.0, 0.0, -0.5) == 0.0


def test_boredom_rises_when_drives_are_negative():
    # (7): dBo/dt = (−Hu − Ho − Cu − Fa)/30 − dec
    # drives −0.3, −0.3, −0.15, −0.15 → 0.9/30 = 0.03 /s, minus 0.01 decay
    assert emotions.boredom(0.0, 1.0, -0.15, -0.3, -0.3, -0.15, decay=0.01) == pytest.approx(0.02)
    assert emotions.boredom(0.0, 1.0, 0.3, 0.3, 0.3, 0.3) == pytest.approx(-0.04)


def test_happiness_falls_with_positive_drives_and_other_emotions():
    # (8): dHa/dt = −((Hu+|Hu|) + (Ho+|Ho|) + 2An + 2Fe)/40
    #               − ((Cu+|Cu|) + (Fa+|Fa|) + 2Bo)/100 + dec
    # Fa=0.5, Hu=0.2, Ho=-0.4, Cu=0.25, Fe=0.1, An=0.3, Bo=-0.5, rise=0.05:
    # major = (0.4 + 0 + 0.6 + 0.2)/40 = 0.03; minor = (0.5 + 1.0 − 1.0)/100 = 0.005
    # rate = −0.03 − 0.005 + 0.05 = 0.015 /s; over 2 s: +0.03
    assert (emotions.happiness(0.2, 2.0, 0.5, 0.2, -0.4, 0.25, 0.1, 0.3, -0.5, rise=0.05)
            == pytest.approx(0.23))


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


def test_an_emotion_relaxes_towards_its_drive_terms_with_its_time_constant():
    # (5) with τ = 10 s: dFe/dt = r − Fe/τ, r = Fa/15 = 0.03 /s held:
    #     Fe(t) = rτ + (Fe0 − rτ)·e^(−t/τ)
    # from Fe0 = −0.5 over 5 s: 0.3 + (−0.8)·e^(−0.5) = −0.1852245..
    assert (emotions.fear(-0.5, 5.0, 0.45, 0.0, 0.0, relaxation_time=10.0)
            == pytest.approx(-0.1852245, abs=1e-7))
    # held long enough it settles at rτ = 0.3, not at a clamp; in one step or in a hundred
    settled = -0.5
    for _ in range(100):
        settled = emotions.fear(settled, 2.0, 0.45, 0.0, 0.0, relaxation_time=10.0)
    assert settled == pytest.approx(0.3, abs=1e-6)
    assert (emotions.fear(-0.5, 200.0, 0.45, 0.0, 0.0, relaxation_time=10.0)
            == pytest.approx(0.3, abs=1e-6))
    # with no drive terms it decays to 0: Happiness 0.8 over one τ → 0.8/e
    assert (emotions.happiness(0.8, 10.0, 0, 0, 0, 0, 0, 0, 0, relaxation_time=10.0)
            == pytest.approx(0.2943036, abs=1e-7))


def test_the_neutral_decays_make_the_emotions_zero_on_average_over_the_balanced_band():
    """The constant part of each decay is the mean of the emotion's drive terms with every drive
    spread evenly over [-0.5, 0.5] (paper-readings §2): checked by averaging the rates over the
    midpoints of ten equal bins per drive, on which the means of max(d, 0) and |d| are exact."""
    import itertools

    import numpy as np

    from emobot_ivs.parameters import DEFAULTS

    grid = np.linspace(-0.45, 0.45, 10)
    rates = {name: [] for name in ('fear', 'anger', 'boredom', 'happiness')}
    for fa, hu, ho, cu in itertools.product(grid, repeat=4):
        dt = 1e-6      # a step so short that the rate is the change per second
        rates['fear'].append(emotions.fear(0, dt, fa, ho, cu, decay=DEFAULTS['fear_decay']) / dt)
        rates['anger'].append(
            emotions.anger(0, dt, fa, hu, ho, cu, decay=DEFAULTS['anger_decay']) / dt)
        rates['boredom'].append(
            emotions.boredom(0, dt, fa, hu, ho, cu, decay=DEFAULTS['boredom_decay']) / dt)
        rates['happiness'].append(emotions.happiness(0, dt, fa, hu, ho, cu, 0, 0, 0,
                                                     rise=DEFAULTS['happiness_decay']) / dt)
    for name, values in rates.items():
        assert np.mean(values) == pytest.approx(0.0, abs=1e-6), name
