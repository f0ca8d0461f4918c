"""The one parameter table shared by ivs_node and ivs_replay."""
import pytest

from emobot_common.contract import INTERNAL_VALUES

from emobot_ivs.parameters import DEFAULTS, PARAMETERS, SIM62_VALUES, resolve

BY_NAME = {spec.name: spec for spec in PARAMETERS}


def test_the_required_parameters_exist_with_ranges():
    for name in ('fear_decay', 'anger_decay', 'boredom_decay', 'happiness_decay', 'update_rate',
                 'value_set'):
        assert name in BY_NAME
    for value in INTERNAL_VALUES:
        assert BY_NAME[f'{value}_initial'].min == -1.0 and BY_NAME[f'{value}_initial'].max == 1.0
    for value in SIM62_VALUES:
        assert f'sim62_{value}_initial' in BY_NAME
    names = [entry.name for entry in PARAMETERS]
    assert len(names) == len(set(names))
    for entry in PARAMETERS:
        assert entry.description
        if not isinstance(entry.default, str):
            assert entry.min <= entry.default <= entry.max, entry.name


def test_the_printed_coefficients_are_the_defaults():
    assert (DEFAULTS['fatigue_rise_time'], DEFAULTS['fatigue_fall_time']) == (120.0, 40.0)
    assert (DEFAULTS['hunger_rise_time'], DEFAULTS['hunger_food_reduction']) == (60.0, 2.0 / 3.0)
    assert ((DEFAULTS['homesickness_rise_time'], DEFAULTS['homesickness_fall_time'])
            == (240.0, 20.0))
    assert (DEFAULTS['curiosity_rise_time'], DEFAULTS['curiosity_fall_time']) == (60.0, 1.0)
    assert (DEFAULTS['happiness_major_divisor'] == 40.0
            and DEFAULTS['anger_curiosity_divisor'] == 100.0)


def test_resolve_parses_text_overrides_and_keeps_the_rest_at_defaults():
    values = resolve({'fear_decay': '0.25', 'value_set': 'sim62'})
    assert values['fear_decay'] == 0.25 and values['value_set'] == 'sim62'
    assert values['anger_decay'] == DEFAULTS['anger_decay']


@pytest.mark.parametrize('overrides, message', [
    ({'no_such_parameter': '1'}, "unknown parameter 'no_such_parameter'"),
    ({'fear_decay': 'fast'}, "'fear_decay' = 'fast': not a number"),
    ({'fear_decay': '-1'}, r"'fear_decay' = -1.0: outside \[0, 10\]"),
    ({'fatigue_rise_time': '0'}, "'fatigue_rise_time' = 0.0: outside"),
    ({'fear_initial': '1.5'}, "'fear_initial' = 1.5: outside"),
    ({'update_rate': 'nan'}, "'update_rate' = nan: must be a finite number"),
    ({'value_set': 'happy'}, "'value_set' = 'happy': must be one of"),
])
def test_resolve_rejects_bad_values_naming_the_parameter(overrides, message):
    with pytest.raises(ValueError, match=message):
        resolve(overrides)
