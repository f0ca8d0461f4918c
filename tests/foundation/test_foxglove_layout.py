"""The Foxglove layout in emobot_bringup/layouts shows the graph's topics, with their fields."""
import json
import os

import pytest

from emobot_bag.contract_topics import run_topics
from emobot_bringup.foxglove_channels import LAYOUT

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PATH = os.path.join(ROOT, 'src', 'emobot_bringup', 'layouts', LAYOUT)
TOPICS = {'/' + name.lstrip('/'): type_name for name, type_name in run_topics().items()}


def layout():
    with open(PATH) as stream:
        return json.load(stream)


def panels(node):
    """The panel ids of the layout tree."""
    if isinstance(node, str):
        return [node]
    return panels(node['first']) + panels(node['second'])


def message_paths():
    for panel, config in layout()['configById'].items():
        for path in config.get('paths', []):
            yield panel, path['value']


def test_every_panel_of_the_tree_is_configured_and_every_configuration_is_shown():
    data = layout()
    assert sorted(panels(data['layout'])) == sorted(data['configById'])


def test_it_has_the_arena_the_drives_the_emotions_the_behaviour_the_box_and_the_rewards():
    config = layout()['configById']
    kinds = {panel.split('!')[0] for panel in config}
    assert {'3D', 'Plot', 'StateTransitions'} <= kinds
    assert config['3D!arena']['topics']['/arena/markers']['visible']
    shown = {value for _, value in message_paths()}
    assert {f'/ivs/{name}.data' for name in ('fatigue', 'hunger', 'homesickness', 'curiosity',
                                             'fear', 'anger', 'boredom', 'happiness')} <= shown
    assert {'/behaviour.data', '/selector/box.data', '/reward.data'} <= shown


@pytest.mark.parametrize('panel,value', list(message_paths()))
def test_every_plotted_path_is_a_field_of_a_topic_of_the_graph(panel, value):
    topic, field = value.split('.', 1)
    assert topic in TOPICS, f'{panel}: {topic} is no topic of a run'
    assert TOPICS[topic].startswith('std_msgs/msg/') and field == 'data', f'{panel}: {value}'


def test_every_topic_of_the_3d_panel_is_a_topic_of_the_graph():
    for topic in layout()['configById']['3D!arena']['topics']:
        assert topic in TOPICS
