"""emobot_common.schema: one dataclass gives the parameters, the check and the docs table."""
from dataclasses import dataclass
import re

import pytest

from emobot_common.schema import (
    check,
    from_params,
    markdown_table,
    param_specs,
    resolve,
    setting,
    setting_map,
    settings_of,
)


@dataclass
class Inner:
    gain: float = setting(2.0, 'a gain', min=0.0, max=5.0, name='inner_gain')


@dataclass
class Outer:
    mode: str = setting('a', 'the mode', choices=('a', 'b'))
    names: tuple = setting(('x',), 'some names')
    count: int = setting(3, 'how many', min=1)
    weights: dict = setting_map({'p': 1.0, 'q': 0.0}, 'weight of {key}', name='weight_{key}')
    inner: Inner = settings_of(Inner)


def test_the_parameters_are_the_fields_flat_with_their_own_names():
    specs = param_specs(Outer)
    assert [s.name for s in specs] == ['mode', 'names', 'count', 'weight_p', 'weight_q',
                                       'inner_gain']
    by_name = {s.name: s for s in specs}
    assert by_name['names'].default == ['x']          # a ROS string array, not a tuple
    assert by_name['weight_q'].description == 'weight of q'
    assert by_name['inner_gain'].min == 0.0 and by_name['inner_gain'].max == 5.0
    assert by_name['mode'].choices == ('a', 'b') and all(s.read_only for s in specs)


def test_from_params_builds_the_instance_and_keeps_defaults_for_what_is_missing():
    made = from_params(Outer, {'names': ['y', 'z'], 'weight_q': 4.0, 'inner_gain': 1.5})
    assert made == Outer(names=('y', 'z'), weights={'p': 1.0, 'q': 4.0}, inner=Inner(gain=1.5))
    assert from_params(Outer, {'names': None}).names == ()        # `names:=[]` on the command line


@pytest.mark.parametrize('bad, message', [
    (dict(mode='c'), "parameter 'mode' = 'c': must be one of ['a', 'b']"),
    (dict(count=0), "parameter 'count' = 0: outside [1, inf]"),
    (dict(weights={'p': float('nan')}), "parameter 'weight_p' = nan: must be a finite number"),
    (dict(weights={'r': 1.0}), "weight_r: 'r' is not one of ['p', 'q']"),
    (dict(inner=Inner(gain=9.0)), "parameter 'inner_gain' = 9.0: outside [0, 5]"),
])
def test_check_names_the_parameter_that_is_wrong(bad, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        check(Outer(**bad))


def test_resolve_checks_a_table_and_turns_text_into_numbers():
    specs = param_specs(Outer)
    values = resolve(specs, {'count': '5', 'mode': 'b'})
    assert values['count'] == 5.0 and values['mode'] == 'b' and values['inner_gain'] == 2.0
    with pytest.raises(ValueError,
                       match=re.escape("unknown gain 'speed' (known: count, inner_gain")):
        resolve(specs, {'speed': 1.0}, kind='gain')
    with pytest.raises(ValueError, match=re.escape("gain 'count' = 'many': not a number")):
        resolve(specs, {'count': 'many'}, kind='gain')


def test_a_field_without_a_description_is_refused():
    @dataclass
    class Undescribed:
        speed: float = 1.0
    with pytest.raises(TypeError, match='Undescribed.speed'):
        param_specs(Undescribed)


def test_the_docs_table_has_one_row_a_parameter():
    table = markdown_table(param_specs(Outer)).splitlines()
    assert table[0] == '| parameter | type | default | range | meaning |'
    assert '| mode | string | a | a, b | the mode |' in table
    assert '| names | string[] | [x] |  | some names |' in table
    assert '| count | int | 3 | ≥ 1 | how many |' in table
    assert '| inner_gain | double | 2 | 0 – 5 | a gain |' in table
    assert len(table) == 2 + 6
