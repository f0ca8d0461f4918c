"""The node's parameters come from the core's schema, and docs/selector.md shows exactly them."""
import os

from emobot_common.schema import from_params, markdown_table

from emobot_selector.node import PARAMS
from emobot_selector.selector import SelectorConfig

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REGENERATE = ("python -c 'from emobot_selector.node import PARAMS; "
              "from emobot_common.schema import markdown_table; print(markdown_table(PARAMS))'")


def test_the_declared_defaults_build_the_default_configuration():
    assert (from_params(SelectorConfig, {spec.name: spec.default for spec in PARAMS})
            == SelectorConfig())


def test_a_parameter_reaches_its_field_even_when_named_otherwise():
    config = from_params(SelectorConfig, {'emotion_good_max': 0.4, 'weight_valence': 2.0,
                                          'current_credit': None, 'hysteresis': 0.0})
    assert config.reinforcement.good_max == 0.4
    assert config.weights['valence'] == 2.0 and config.weights['human'] == 1.0
    assert config.current_credit == () and config.hysteresis == 0.0


def test_the_docs_table_is_the_declared_one():
    with open(os.path.join(ROOT, 'docs', 'selector.md')) as src:
        text = src.read()
    assert markdown_table(PARAMS) in text, f'docs/selector.md: paste the output of\n{REGENERATE}'


def test_every_parameter_is_named_once_and_described():
    assert all(spec.description for spec in PARAMS)
    assert len({spec.name for spec in PARAMS}) == len(PARAMS)
