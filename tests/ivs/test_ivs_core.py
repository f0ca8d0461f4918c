"""The IVS core: update order, clamping, the food edge, sub-steps and the tick protocol."""
import math

import pytest

from emobot_common.contract import INTERNAL_VALUES

from emobot_ivs.ivs import InternalValueSystem, TickIntegrator
from emobot_ivs.value_sets import VALUE_SETS, Inputs

NO_DECAY = {**{f'{e}_decay': 0.0 for e in ('fear', 'anger', 'boredom', 'happiness')},
            **{f'{e}_relaxation_time': 1e9 for e in ('fear', 'anger', 'boredom', 'happiness')}}
IDLE = Inputs(active=False, food=False, home=False, distraction=False)
MOVING = Inputs(active=True, food=False, home=False, distraction=False)
FOOD = Inputs(active=True, food=True, home=False, distraction=False)


def test_one_step_applies_drives_first_then_emotions_then_happiness_from_the_new_emotions():
    ivs = InternalValueSystem({**NO_DECAY, 'update_rate': 1.0 / 6.0})    # one step of 6 s
    values = dict(zip(INTERNAL_VALUES, ivs.step(6.0, MOVING)))
    # drives: Fa 6/120, Hu 6/60, Ho 6/240, Cu 6/60
    assert values['fatigue'] == pytest.approx(0.05)
    assert values['hunger'] == pytest.approx(0.1)
    assert values['homesickness'] == pytest.approx(0.025)
    assert values['curiosity'] == pytest.approx(0.1)
    # Fe: 6·(0.05/15 + 0.05/20 + 0.1/30) = 6·0.0091666.. = 0.055
    # (from the new drives; the old ones are 0)
    assert values['fear'] == pytest.approx(0.055)
    # An: 6·(0.1/10 + 0.025/35 + 0.2/100 − 0.05/30) = 6·0.0110476.. = 0.0662857..
    assert values['anger'] == pytest.approx(0.0662857, abs=1e-7)
    # Bo: 6·(−0.275/30) = −0.055
    assert values['boredom'] == pytest.approx(-0.055)
    # Ha from the new Fe, An, Bo:
    #    6·(−((Hu+|Hu|) + (Ho+|Ho|) + 2An + 2Fe)/40 − ((Cu+|Cu|) + (Fa+|Fa|) + 2Bo)/100)
    #  = 6·(−(0.2 + 0.05 + 0.1325714 + 0.11)/40 − (0.2 + 0.1 − 0.11)/100)
    #  = 6·(−(0.36 + 0.1325714)/40 − 0.0019) = −0.0852857
    # (with the old emotions, all 0, it would be −0.0555)
    assert values['happiness'] == pytest.approx(-0.0852857, abs=1e-7)


def test_food_reduces_hunger_once_per_rising_edge_and_before_row_zero_food_counts_as_off():
    ivs = InternalValueSystem({'hunger_initial': 1.0})
    hunger = [ivs.step(0.0, x)[1] for x in (FOOD, FOOD, MOVING, FOOD, FOOD)]
    assert hunger == pytest.approx([1 / 3, 1 / 3, 1 / 3, -1 / 3, -1 / 3])


def test_food_edge_applies_once_even_when_the_interval_is_split_into_sub_steps():
    ivs = InternalValueSystem({'hunger_initial': 0.5, 'update_rate': 100.0})
    ivs.step(0.0, MOVING)
    assert ivs.step(1.0, FOOD)[1] == pytest.approx(0.5 - 2 / 3)      # 100 sub-steps, one reduction


def test_an_interval_is_integrated_in_sub_steps_of_at_most_one_over_update_rate():
    params = {'update_rate': 20.0}
    ivs = InternalValueSystem(params)
    stepped = ivs.step(1.0, MOVING)
    by_hand = ivs.value_set.initial(ivs.params)
    for _ in range(20):
        by_hand = VALUE_SETS['emobot'].step(by_hand, 0.05, MOVING, False, ivs.params)
    assert stepped == pytest.approx(by_hand, abs=1e-15)
    coarse = InternalValueSystem({'update_rate': 1.0}).step(1.0, MOVING)
    assert coarse[:4] == pytest.approx(stepped[:4], abs=1e-12)         # drives do not care ...
    assert coarse[4:] != pytest.approx(stepped[4:], abs=1e-9)         # ... the Euler emotions do


def test_every_value_stays_within_plus_minus_one_over_a_long_run():
    ivs = InternalValueSystem()
    for inputs in (MOVING, IDLE) * 3:
        values = ivs.step(500.0, inputs)
        assert all(-1.0 <= v <= 1.0 for v in values)
    assert values[0] == -1.0                  # 500 s at rest: Fatigue at its floor
    assert values[1] == 1.0                   # no food for 3000 s: Hunger at its ceiling


def test_initial_values_come_from_the_parameters():
    ivs = InternalValueSystem({'fear_initial': 0.5, 'curiosity_initial': -0.25})
    assert dict(zip(ivs.names, ivs.values)) == {**dict.fromkeys(INTERNAL_VALUES, 0.0),
                                                'fear': 0.5, 'curiosity': -0.25}


@pytest.mark.parametrize('dt', [-0.1, math.nan, math.inf])
def test_a_bad_time_step_is_refused(dt):
    with pytest.raises(ValueError, match='time step'):
        InternalValueSystem().step(dt, IDLE)


def test_tick_integrator_takes_dt_from_stamps_and_never_steps_back_in_time():
    ticks = TickIntegrator(InternalValueSystem({'hunger_initial': 1.0}))
    first, status = ticks.on_input(10.0, IDLE)
    assert status == 'new' and first[0] == 0.0             # first input: Δt = 0
    second, status = ticks.on_input(16.0, FOOD)
    assert status == 'new'
    assert second[0] == pytest.approx(6.0 / 120)           # Δt = 6 s of activity
    assert second[1] == pytest.approx(1 / 3)
    old, status = ticks.on_input(13.0, IDLE)               # older, unknown: no step back in time
    assert status == 'stale' and old == second
    third, status = ticks.on_input(16.05, MOVING)
    assert status == 'new' and third[0] == pytest.approx(6.05 / 120)


def test_the_sim62_set_has_its_own_names_and_initial_values():
    ivs = InternalValueSystem({'value_set': 'sim62', 'sim62_joy_initial': 0.5})
    assert ivs.names == ('boredom', 'curiosity', 'home_sweet_home', 'joy', 'tiredness')
    assert ivs.values == (0.0, 0.0, 0.0, 0.5, 0.0)


def test_sim62_equations_by_hand():
    ivs = InternalValueSystem({'value_set': 'sim62', 'update_rate': 0.1})
    # 6 s moving, nothing seen: Bo +6/60, Cu +6/90, HsH +6/240, Joy +6/60, Ti +6/120
    assert ivs.step(6.0, MOVING) == pytest.approx((0.1, 6 / 90, 0.025, 0.1, 0.05))
    # 2 s exploring (moving and distracted) with a food light: Bo −2/5, Cu −2/3, HsH +2/240,
    # Joy −2/3 once (no rise while the light is seen), Ti +2/120
    explore = Inputs(active=True, food=True, home=False, distraction=True)
    assert ivs.step(2.0, explore) == pytest.approx(
        (0.1 - 0.4, 6 / 90 - 2 / 3, 0.025 + 2 / 240, 0.1 - 2 / 3, 0.05 + 2 / 120))
    # 1 s resting at home: Bo +1/60, Cu +1/90, HsH −1/20 (clamped at −1 later), Joy +1/60, Ti −1/40
    home = Inputs(active=False, food=False, home=True, distraction=False)
    before = ivs.values
    after = ivs.step(1.0, home)
    assert ([a - b for a, b in zip(after, before)]
            == pytest.approx([1 / 60, 1 / 90, -1 / 20, 1 / 60, -1 / 40]))
    # resting away from home: Home sweet Home holds (it grows with distance, and resting
    # covers none)
    assert ivs.step(5.0, IDLE)[2] == after[2]
