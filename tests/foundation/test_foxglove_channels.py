"""The Foxglove bridge's rules without ROS: channel table, demand per topic, busy-port check."""
import socket

import pytest

from emobot_bag.msgdefs import DefinitionError
from emobot_bringup.foxglove_channels import (
    MESSAGE_ENCODING,
    SCHEMA_ENCODING,
    ChannelTable,
    Demand,
    port_in_use,
    port_problem,
)


def definition(type_name):
    if type_name.startswith('missing_msgs/'):
        raise DefinitionError(f'message type {type_name!r}: package is not installed')
    return f'# the text of {type_name}\n'


def test_every_published_topic_becomes_a_cdr_channel_with_its_ros2msg_schema():
    table = ChannelTable(definition)
    changes = table.update({'/clock': ('rosgraph_msgs/msg/Clock',),
                            '/ivs/state': ('emobot_interfaces/msg/InternalValues',)})
    assert [(c.topic, c.type_name, c.schema) for c in changes.added] == [
        ('/clock', 'rosgraph_msgs/msg/Clock', '# the text of rosgraph_msgs/msg/Clock\n'),
        ('/ivs/state', 'emobot_interfaces/msg/InternalValues',
         '# the text of emobot_interfaces/msg/InternalValues\n')]
    assert changes.removed == [] and changes.refused == []
    assert (MESSAGE_ENCODING, SCHEMA_ENCODING) == ('cdr', 'ros2msg')


def test_the_schema_is_the_definition_the_recorder_writes():
    from emobot_bag import msgdefs
    assert ChannelTable().update({'/x': ('std_msgs/msg/Float32',)}).added[0].schema == \
        msgdefs.full_definition('std_msgs/msg/Float32')


def test_a_topic_that_appears_later_is_added_and_one_that_goes_is_removed():
    table = ChannelTable(definition)
    table.update({'/clock': ('rosgraph_msgs/msg/Clock',)})
    changes = table.update(
        {'/clock': ('rosgraph_msgs/msg/Clock',), '/reward': ('std_msgs/msg/Float32',)})
    assert [c.topic for c in changes.added] == ['/reward'] and changes.removed == []
    changes = table.update({'/reward': ('std_msgs/msg/Float32',)})
    assert changes.added == [] and changes.removed == ['/clock']
    assert set(table.channels) == {'/reward'}


def test_a_type_change_takes_the_channel_back_and_advertises_the_new_one():
    table = ChannelTable(definition)
    table.update({'/cmd_vel': ('geometry_msgs/msg/TwistStamped',)})
    changes = table.update({'/cmd_vel': ('geometry_msgs/msg/Twist',)})
    assert (changes.removed == ['/cmd_vel']
            and [c.type_name for c in changes.added] == ['geometry_msgs/msg/Twist'])


def test_topics_that_cannot_be_served_are_told_once():
    table = ChannelTable(definition)
    published = {'/two': ('std_msgs/msg/Bool', 'std_msgs/msg/String'),
                 '/odd': ('missing_msgs/msg/Thing',)}
    changes = table.update(published)
    assert changes.added == []
    assert [topic for topic, _ in changes.refused] == ['/odd', '/two']
    assert ('several types' in dict(changes.refused)['/two']
            and 'not installed' in dict(changes.refused)['/odd'])
    assert table.update(published).refused == []
    changes = table.update({'/two': ('std_msgs/msg/Bool',)})         # settled on one type
    assert [c.topic for c in changes.added] == ['/two']


def test_a_topic_is_read_from_the_first_client_to_the_last():
    demand = Demand()
    assert demand.subscribe(1, '/clock') is True
    assert demand.subscribe(2, '/clock') is False
    assert demand.unsubscribe(1, '/clock') is False and demand.wanted('/clock')
    assert demand.unsubscribe(2, '/clock') is True and not demand.wanted('/clock')


def test_an_unsubscribe_nobody_asked_for_changes_nothing():
    demand = Demand()
    assert demand.unsubscribe(7, '/clock') is False
    demand.subscribe(1, '/clock')
    assert demand.unsubscribe(7, '/clock') is False and demand.wanted('/clock')


def test_a_topic_that_goes_forgets_its_clients():
    demand = Demand()
    demand.subscribe(1, '/clock')
    demand.drop('/clock')
    assert not demand.wanted('/clock') and demand.subscribe(1, '/clock') is True


def test_a_port_held_by_a_listening_socket_is_in_use_and_a_free_one_is_not():
    with socket.socket() as holder:
        holder.bind(('127.0.0.1', 0))
        holder.listen()
        port = holder.getsockname()[1]
        assert port_in_use('127.0.0.1', port)
    assert not port_in_use('127.0.0.1', port)


def test_an_address_that_is_not_of_this_machine_is_an_error_not_a_busy_port():
    with pytest.raises(OSError):
        port_in_use('192.0.2.1', 8765)


def test_a_busy_port_is_told_in_one_line_naming_the_port_and_the_ways_out():
    with socket.socket() as holder:
        holder.bind(('127.0.0.1', 0))
        holder.listen()
        port = holder.getsockname()[1]
        text = port_problem('127.0.0.1', port)
    assert '\n' not in text and str(port) in text and 'in use' in text
    assert '--foxglove-port' in text and '--no-foxglove' in text
    assert port_problem('127.0.0.1', port) is None


def test_a_port_that_cannot_be_listened_on_for_another_reason_is_told_too():
    text = port_problem('192.0.2.1', 8765)
    assert '\n' not in text and 'cannot be listened on' in text
