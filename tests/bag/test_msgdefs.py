"""Message definitions and type hashes as rosbag2 writes them (emobot_bag.msgdefs)."""
import re

import pytest
from rosbags.typesys import get_types_from_msg

from emobot_bag import msgdefs

DELIMITER = '\n' + '=' * 80 + '\nMSG: '


def test_a_type_without_dependencies_is_its_msg_file():
    text = msgdefs.full_definition('std_msgs/msg/Bool')
    assert DELIMITER not in text
    assert re.search(r'^bool data$', text, re.M)


def test_dependencies_follow_once_each_in_rosbag2_order():
    text = msgdefs.full_definition('nav_msgs/msg/Odometry')
    names = re.findall(r'^MSG: (\S+)$', text, re.M)
    # Depth first over the sorted field types of each definition, each type once.
    assert names == ['geometry_msgs/PoseWithCovariance', 'geometry_msgs/Pose',
                     'geometry_msgs/Point', 'geometry_msgs/Quaternion',
                     'geometry_msgs/TwistWithCovariance', 'geometry_msgs/Twist',
                     'geometry_msgs/Vector3', 'std_msgs/Header', 'builtin_interfaces/Time']
    for block in text.split(DELIMITER)[1:]:
        assert block.split('\n', 1)[0] in names


def test_the_top_level_text_comes_first_unchanged():
    text = msgdefs.full_definition('sensor_msgs/msg/Range')
    path = msgdefs._interface_file('sensor_msgs/msg/Range', '.msg')
    with open(path, encoding='utf-8') as handle:
        assert text.startswith(handle.read() + DELIMITER)


@pytest.mark.parametrize('type_name', [
    'visualization_msgs/msg/MarkerArray', 'std_msgs/msg/Float32MultiArray',
    'rosgraph_msgs/msg/Clock', 'emobot_interfaces/msg/SensorFrame',
    'emobot_interfaces/msg/VirtualSensors', 'emobot_interfaces/msg/InternalValues',
    'emobot_interfaces/msg/Selection', 'emobot_interfaces/msg/Contacts'
])
def test_an_independent_parser_reads_every_definition_of_the_run(type_name):
    """rosbags parses the concatenated text into the type and all its dependencies."""
    text = msgdefs.full_definition(type_name)
    parts = text.split(DELIMITER)
    types = get_types_from_msg(parts[0], type_name)
    for part in parts[1:]:
        name, body = part.split('\n', 1)
        package, short = name.split('/')
        types.update(get_types_from_msg(body, f'{package}/msg/{short}'))
    assert type_name in types and len(types) == len(parts)


def test_type_hash_is_rihs01_of_the_type_itself():
    digest = msgdefs.type_hash('sensor_msgs/msg/Range')
    assert re.fullmatch(r'RIHS01_[0-9a-f]{64}', digest)
    assert digest != msgdefs.type_hash('std_msgs/msg/Header')


def test_missing_packages_and_malformed_names_are_named_in_the_error():
    with pytest.raises(msgdefs.DefinitionError, match='no_such_pkg'):
        msgdefs.full_definition('no_such_pkg/msg/Thing')
    with pytest.raises(msgdefs.DefinitionError, match='NoSuchType'):
        msgdefs.type_hash('std_msgs/msg/NoSuchType')
    with pytest.raises(msgdefs.DefinitionError, match='pkg/msg/Type'):
        msgdefs.full_definition('not a type')
