"""Each reinforcement source of §5.5 and Fig. 11's periodic punishment, before weighting."""
import math

import numpy as np
import pytest

from emobot_common.contract import NOMINAL_SPEED, NUM_IR

from emobot_selector.reinforcement import (
    ReinforcementConfig,
    ReinforcementInput,
    ReinforcementSources,
    closeness,
    forward_ratio,
    reinforcement_input_from,
)

DT = 0.05
CALM = {'fear': -0.5, 'anger': -0.5, 'boredom': -0.5, 'happiness': 0.5}


def ranges(nearest=math.inf):
    r = np.full(NUM_IR, math.inf)
    r[4] = nearest
    return r


def test_closeness_from_ranges():
    assert closeness(ranges(), 0.3) == 0.0
    assert closeness(ranges(0.5), 0.3) == 0.0
    assert closeness(ranges(0.3), 0.3) == 0.0
    assert closeness(ranges(0.2), 0.3) == pytest.approx(0.5)
    assert closeness(ranges(0.10), 0.3) == pytest.approx(1.0)
    assert closeness(ranges(-math.inf), 0.3) == 1.0          # REP 117: too close
    assert closeness(ranges(math.nan), 0.3) == 0.0           # invalid reading: no evidence


def test_forward_ratio():
    assert forward_ratio(NOMINAL_SPEED, 0.0) == 1.0
    assert forward_ratio(0.0, 1.0) == -1.0
    assert forward_ratio(-NOMINAL_SPEED, 0.0) == -1.0
    assert forward_ratio(0.0, 0.0) == 0.0
    assert forward_ratio(math.nan, 0.0) == 0.0
    assert forward_ratio(NOMINAL_SPEED, math.radians(96.0)) == pytest.approx(0.0)


def test_objective_is_a_rate_times_dt():
    sources = ReinforcementSources(ReinforcementConfig())
    free = sources.update(
        0.0, DT, {},
        ReinforcementInput(in_contact=False, ranges=ranges(), v=NOMINAL_SPEED, omega=0.0))
    assert free == {'objective': pytest.approx(DT)}
    stuck = sources.update(
        DT, DT, {}, ReinforcementInput(in_contact=True, ranges=ranges(0.1), v=0.0, omega=1.0))
    assert stuck['objective'] == pytest.approx(-3 * DT)         # contact, closest, pure turning
    twice = ReinforcementSources(ReinforcementConfig()).update(
        0.0, 2 * DT, {}, ReinforcementInput(in_contact=True))
    assert twice['objective'] == pytest.approx(-2 * DT)


def test_trigger_events_are_edges():
    sources = ReinforcementSources(
        ReinforcementConfig(event_food=2.0, event_home=0.5, event_contact=-1.0))
    seq = [ReinforcementInput(food=False, home=False, contact_count=3.0),   # baseline, nothing yet
           ReinforcementInput(food=True, home=False, contact_count=3.0),    # Food discovered
           # still on it: no second reward
           ReinforcementInput(food=True, home=False, contact_count=3.0),
           # Home reached, two contacts
           ReinforcementInput(food=False, home=True, contact_count=5.0),
           ReinforcementInput(food=True, home=True, contact_count=5.0)]     # Food again
    got = [sources.update(k * DT, DT, {}, obs).get('events', 0.0) for k, obs in enumerate(seq)]
    assert got == [0.0, 2.0, 0.0, 0.5 - 2.0, 2.0]


EMOTION = {'emotion'}     # the valence source follows the same values; it has a test of its own


def test_emotion_good_region_and_unwanted_threshold():
    sources = ReinforcementSources(
        ReinforcementConfig(good_max=0.0, good_happiness_min=0.0, unwanted_threshold=0.5))
    assert sources.update(0.0, DT, CALM, None, EMOTION) == {'emotion': pytest.approx(DT)}
    unhappy = dict(CALM, happiness=-0.1)
    assert 'emotion' not in sources.update(DT, DT, unhappy, None, EMOTION)
    afraid = dict(CALM, fear=0.6)
    # crossing upwards
    assert sources.update(2 * DT, DT, afraid, None, EMOTION) == {'emotion': -1.0}
    assert 'emotion' not in sources.update(3 * DT, DT, afraid, None, EMOTION)  # staying above
    assert sources.update(4 * DT, DT, dict(afraid, anger=0.5), None, EMOTION) == {'emotion': -1.0}
    assert sources.update(5 * DT, DT, CALM, None, EMOTION) == {'emotion': pytest.approx(DT)}
    assert 'emotion' not in ReinforcementSources(ReinforcementConfig()).update(
        0.0, DT, {'fear': 0.0}, None)


def test_periodic_punishment_every_interval():
    sources = ReinforcementSources(ReinforcementConfig(periodic_interval=30.0))
    times = np.round(np.arange(0.0, 95.0, DT), 6)
    hits = [t for t in times if sources.update(t, DT, {}, None).get('periodic')]
    assert hits == [30.0, 60.0, 90.0]
    # 120, 150, 180 s in one gap
    assert sources.update(200.0, 105.05, {}, None) == {'periodic': -3.0}


def test_state_round_trip():
    sources = ReinforcementSources(ReinforcementConfig(periodic_interval=1.0))
    sources.update(0.0, DT, CALM, ReinforcementInput(food=True, contact_count=2.0))
    again = ReinforcementSources(ReinforcementConfig(periodic_interval=1.0))
    again.restore(sources.state())
    assert again.update(1.0, DT, CALM, ReinforcementInput(food=True, contact_count=2.0)) == \
        sources.update(1.0, DT, CALM, ReinforcementInput(food=True, contact_count=2.0))


def test_observation_from_snapshots():
    obs = reinforcement_input_from({'active': 1.0, 'food': 1.0, 'home': 0.0},
                                   {'count': 4.0, 'in_contact': 1.0}, None)
    assert ((obs.food, obs.home, obs.contact_count, obs.in_contact, obs.ranges)
            == (True, False, 4.0, True, None))
    assert reinforcement_input_from(None, None, None) == ReinforcementInput()


def test_bad_config():
    with pytest.raises(ValueError, match='safe_distance'):
        ReinforcementConfig(safe_distance=0.05)
    with pytest.raises(ValueError, match='periodic_interval'):
        ReinforcementConfig(periodic_interval=0.0)
