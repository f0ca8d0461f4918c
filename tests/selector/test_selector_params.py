"""The node's parameters: their defaults are the core's defaults, and docs/selector.md lists every one."""
import os
import re

from emobot_selector.node import PARAMS, config_from
from emobot_selector.selector import SelectorConfig

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_parameter_defaults_are_the_core_defaults():
    defaults = {spec.name: spec.default for spec in PARAMS}
    assert config_from(defaults) == SelectorConfig()


def test_every_parameter_is_documented():
    with open(os.path.join(ROOT, 'docs', 'selector.md')) as src:
        text = src.read()
    table = text[text.index('| parameter | type | default |'):]
    documented = set(re.findall(r'[a-z_]+', ' '.join(line.split('|')[1] for line in table.splitlines()
                                                      if line.startswith('|'))))
    missing = [spec.name for spec in PARAMS if spec.name not in documented]
    assert not missing, f'not in the docs/selector.md parameter table: {missing}'


def test_every_parameter_has_a_description():
    assert all(spec.description for spec in PARAMS)
    assert len({spec.name for spec in PARAMS}) == len(PARAMS)
