"""emobot_bringup.shell_tools, core of `scripts/emobot topic|param|service`: CLI, YAML, values."""
import array
import math
import os
import subprocess

from geometry_msgs.msg import TwistStamped
import pytest
from rcl_interfaces.msg import ParameterValue
from std_msgs.msg import Float32, Float32MultiArray, String
from visualization_msgs.msg import MarkerArray

from emobot_bringup import shell_tools as st


def load_type(name):
    package, kind, cls = st.split_type(name)
    module = __import__(f'{package}.{kind}', fromlist=[cls])
    return getattr(module, cls)


@pytest.mark.parametrize('text',
                         ['std_msgs/msg/Float32', 'std_msgs/Float32', 'std_msgs.msg.Float32'])
def test_type_names_in_their_three_spellings(text):
    assert st.split_type(text) == ('std_msgs', 'msg', 'Float32')
    assert st.type_name(load_type(text)) == 'std_msgs/msg/Float32'


@pytest.mark.parametrize('text',
                         ['Float32', 'std_msgs/foo/Float32', 'a/b/c/d', 'std_msgs/msg/Fl oat'])
def test_a_malformed_type_name_is_refused_with_an_example(text):
    with pytest.raises(ValueError, match='std_msgs/msg/Float32'):
        st.split_type(text)


def test_a_message_prints_as_block_yaml_in_field_order():
    msg = TwistStamped()
    msg.header.frame_id = 'base_link'
    msg.header.stamp.sec = 3
    msg.twist.linear.x = 0.25
    text = st.format_yaml(st.to_plain(msg))
    lines = text.splitlines()
    assert lines[:5] == ['header:', '  stamp:', '    sec: 3', '    nanosec: 0',
                         '  frame_id: base_link']
    assert lines[5:8] == ['twist:', '  linear:', '    x: 0.25']


def test_arrays_print_as_lists_and_empty_strings_quoted():
    msg = Float32MultiArray(data=[0.5, -1.0])
    plain = st.to_plain(msg)
    assert plain['data'] == [0.5, -1.0]                 # from array.array('f')
    assert st.format_yaml(plain).endswith('data:\n- 0.5\n- -1.0')
    assert st.format_yaml(st.to_plain(String())) == "data: ''"
    assert st.to_plain(array.array('d', [1.0])) == [1.0]
    assert st.to_plain(b'\x01\x02') == [1, 2]


def test_special_floats_and_a_single_value():
    assert st.format_yaml({'a': math.nan, 'b': -math.inf}) == 'a: .nan\nb: -.inf'
    assert st.format_yaml(0.1) == '0.1'
    assert st.format_yaml('ok') == 'ok'


def test_a_field_path_selects_into_messages_and_lists():
    plain = st.to_plain(Float32MultiArray(data=[0.5, 2.0]))
    assert st.select_field(plain, 'data.1') == 2.0
    assert st.select_field(st.to_plain(TwistStamped()), 'header.stamp.sec') == 0
    with pytest.raises(KeyError, match="no field 'dta'.*layout, data"):
        st.select_field(plain, 'dta')
    with pytest.raises(KeyError, match='index below 2'):
        st.select_field(plain, 'data.2')


def test_a_message_is_filled_from_yaml_or_json_with_nested_fields():
    msg = st.fill_message(TwistStamped(),
                          st.parse_values('{header: {frame_id: odom}, twist: {angular: {z: 1}}}'),
                          load_type)
    assert msg.header.frame_id == 'odom' and msg.twist.angular.z == 1.0
    assert isinstance(msg.twist.angular.z, float)  # an int for a double field is taken as a number
    assert st.fill_message(Float32(), st.parse_values('{"data": -1.5}'), load_type).data == -1.5
    assert st.fill_message(Float32(), st.parse_values(''), load_type).data == 0.0


def test_lists_of_messages_and_of_bytes_are_filled():
    markers = st.fill_message(MarkerArray(), {'markers': [{'ns': 'a', 'id': 2}, {'ns': 'b'}]},
                              load_type)
    assert [(m.ns, m.id) for m in markers.markers] == [('a', 2), ('b', 0)]
    value = st.fill_message(ParameterValue(), {'type': 5, 'byte_array_value': [1, 255]}, load_type)
    assert list(value.byte_array_value) == [b'\x01', b'\xff']


@pytest.mark.parametrize('values, message', [
    ({'dat': 1.0}, "no field 'dat' in std_msgs/msg/Float32 \\(its fields: data\\)"),
    ({'data': 'x'}, "'data' is float: 'x' is not a number"),
    ({'data': True}, 'not a number'),
])
def test_a_wrong_field_or_value_is_named(values, message):
    with pytest.raises(ValueError, match=message):
        st.fill_message(Float32(), values, load_type)


def test_nested_errors_name_the_whole_path():
    with pytest.raises(ValueError, match="no field 'twist.linear.w'"):
        st.fill_message(TwistStamped(), {'twist': {'linear': {'w': 1}}}, load_type)
    with pytest.raises(ValueError,
                       match="'markers' is sequence<visualization_msgs/Marker>: give a list"):
        st.fill_message(MarkerArray(), {'markers': 3}, load_type)


@pytest.mark.parametrize('text', ['[1, 2', '5', 'data: 1'])
def test_values_that_are_not_a_dict_are_refused(text):
    if text == 'data: 1':
        assert st.parse_values(text) == {'data': 1}     # YAML block style is a dict too
        return
    with pytest.raises(ValueError):
        st.parse_values(text)


@pytest.mark.parametrize('text, expected', [
    ('true', ('bool', True)),
    ('3', ('integer', 3)),
    ('0.5', ('double', 0.5)),
    ('abc', ('string', 'abc')),
    ('[0.0, -0.4, 0]', ('double_array', [0.0, -0.4, 0.0])),
    ('[1, 2]', ('integer_array', [1, 2])),
    ('[true, false]', ('bool_array', [True, False])),
    ("['a', 'b']", ('string_array', ['a', 'b'])),
    ('fig10.csv', ('string', 'fig10.csv')),
    ('', ('string', '')),
])
def test_parameter_values_are_read_as_ros2_param_set_reads_them(text, expected):
    assert st.parameter_value(text) == expected


@pytest.mark.parametrize('text', ['[1, abc]', '[]', '{a: 1}'])
def test_parameter_values_without_a_parameter_type_are_refused(text):
    with pytest.raises(ValueError):
        st.parameter_value(text)


def test_parameter_kinds_match_rcl_interfaces():
    from rcl_interfaces.msg import ParameterType
    for number, kind in st.PARAMETER_KINDS.items():
        assert getattr(ParameterType, f'PARAMETER_{kind.upper()}') == number
        assert f'{kind}_value' in ParameterValue.get_fields_and_field_types()
    assert st.describe_parameter('double_array', array.array('d', [0.0, -0.4])) == \
        'Double array value is: [0.0, -0.4]'
    assert st.describe_parameter('bool', True) == 'Bool value is: True'


def test_the_rate_over_a_window():
    window = st.RateWindow(window=3)
    assert window.stats() is None and st.format_rate(None) == 'no new messages'
    for t in (0.0, 10.0, 10.5, 11.0, 11.5):  # the first two fall out of the window of 3 intervals
        window.add(t)
    rate, low, high, std, count = window.stats()
    assert (rate, low, high, std, count) == (2.0, 0.5, 0.5, 0.0, 3)
    assert st.format_rate(window.stats()).startswith(
        'average rate: 2.000\n\tmin: 0.500s max: 0.500s')


def test_the_subscription_hears_every_publisher():
    assert st.subscription_qos([(True, True), (True, True)]) == (True, True)
    assert st.subscription_qos([(True, True), (False, False)]) == (False, False)
    assert st.subscription_qos([(True, False)]) == (True, False)
    assert st.subscription_qos([]) == (True, False)


def test_the_command_lines():
    args = st.parse_args(['topic', 'echo', 'ivs/state', '--field', 'values.1', '--once'])
    assert (args.verb, args.command, args.topic_name, args.field, args.once) == \
        ('topic', 'echo', 'ivs/state', 'values.1', True)
    args = st.parse_args(
        ['topic', 'pub', 'reward', 'std_msgs/msg/Float32', '{data: 1.0}', '--rate', '5'])
    assert ((args.message_type, args.values, args.rate, args.once)
            == ('std_msgs/msg/Float32', '{data: 1.0}', 5.0, False))
    args = st.parse_args(['param', 'set', 'sim', 'walls.wooden_wall.offset', '[0.0, -0.4, 0.0]'])
    assert ((args.node_name, args.parameter_name, args.value)
            == ('sim', 'walls.wooden_wall.offset', '[0.0, -0.4, 0.0]'))
    assert st.node_name('sim') == '/sim' and st.node_name('/ns/sim') == '/ns/sim'


def test_a_service_call_takes_its_type_or_finds_it():
    args = st.parse_args(['service', 'call', '/selector/save', 'std_srvs/srv/Trigger'])
    assert (args.service_type, args.values) == ('std_srvs/srv/Trigger', '')
    args = st.parse_args(['service', 'call', '/selector/save'])
    assert args.service_type is None
    args = st.parse_args(['service', 'call', '/x/set', '{data: true}'])
    assert (args.service_type, args.values) == (None, '{data: true}')


@pytest.mark.parametrize('argv',
                         [['topic'], ['topic', 'pub', 't', 'std_msgs/msg/Float32', '--rate', '0'],
                          ['param', 'get', 'sim'], ['service', 'call', '/a', 'nota type', '{}']])
def test_bad_command_lines_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        st.parse_args(argv)
    assert exit_.value.code == 2


EMOBOT = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      'scripts', 'emobot')


def test_scripts_emobot_hands_over_to_a_real_ros2_in_the_chosen_domain(tmp_path):
    fake = tmp_path / 'ros2'
    fake.write_text('#!/bin/sh\necho "ros2 $* in $ROS_DOMAIN_ID"\n')
    fake.chmod(0o755)
    env = dict(os.environ, PATH=f'{tmp_path}:{os.environ["PATH"]}',
               EMOBOT_LIVE_DIR=str(tmp_path / 'live'))
    env.pop('ROS_DOMAIN_ID', None)
    done = subprocess.run(
        [EMOBOT, 'topic', 'echo', '--domain-id', '9', 'ivs/state', '--once', '--field', 'data'],
        env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout == 'ros2 topic echo ivs/state --once --field data in 9\n'
    done = subprocess.run([EMOBOT, 'param', 'set', 'sim', 'walls.wooden_wall.offset',
                           '[0.0, -0.4, 0.0]', '--domain-id=11'],
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.stdout == 'ros2 param set sim walls.wooden_wall.offset [0.0, -0.4, 0.0] in 11\n'


def test_without_ros2_the_help_is_the_shell_tools_own_and_says_when_ros2_takes_over():
    env = dict(os.environ)
    env['PATH'] = os.pathsep.join(p for p in env['PATH'].split(os.pathsep)
                                  if not os.path.exists(os.path.join(p, 'ros2')))
    done = subprocess.run([EMOBOT, 'service', 'call', '--help'], env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert 'usage: scripts/emobot service call' in done.stdout
    assert 'hands over to it' in ' '.join(done.stdout.split())
