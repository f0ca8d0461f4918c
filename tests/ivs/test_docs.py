"""docs/ivs.md and docs/virtual-sensors.md list every parameter with its current default."""
import os
import re

import pytest

from emobot_ivs.parameters import PARAMETERS as IVS_PARAMETERS
from emobot_sensors.parameters import PARAMETERS as SENSOR_PARAMETERS

DOCS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                    'docs')


def table_rows(doc):
    with open(os.path.join(DOCS, doc)) as stream:
        return {
            m.group(1): m.group(2).strip()
            for m in re.finditer(r'^\| `(\w+)` \| \w+ \| ([^|]+) \|', stream.read(), re.MULTILINE)
        }


@pytest.mark.parametrize('doc, parameters', [('ivs.md', IVS_PARAMETERS),
                                             ('virtual-sensors.md', SENSOR_PARAMETERS)])
def test_every_parameter_is_documented_with_its_default(doc, parameters):
    rows = table_rows(doc)
    for entry in parameters:
        default = entry.default
        shown = f"'{default}'" if isinstance(default, str) else f'{default:.6g}'
        assert rows.get(entry.name) == shown, f"{doc}: {entry.name} should show default {shown}"


def test_the_figure_exists():
    with open(os.path.join(DOCS, 'img', 'ivs_20min.png'), 'rb') as stream:
        assert stream.read(8) == b'\x89PNG\r\n\x1a\n'
