"""Parameters declared through emobot_common.ros.params, on a real rclpy node."""
import pytest
import rclpy
from rclpy.node import Node

from emobot_common.ros.params import ParamSpec, declare_parameters

SPECS = [ParamSpec('rate', 20.0, 'a rate (Hz)', min=0.1, max=100.0),
         ParamSpec('mode', 'wta', 'a rule', choices=('wta', 'softmax')),
         ParamSpec('count', 3, 'a count', min=1, max=10)]


@pytest.fixture
def node_with(ros_env):
    contexts = []

    def make(*overrides):
        context = rclpy.Context()
        rclpy.init(args=['--ros-args', *sum((['-p', o] for o in overrides), [])], context=context,
                   domain_id=int(ros_env['ROS_DOMAIN_ID']))
        contexts.append(context)
        return Node('params_test', context=context)
    yield make
    for context in contexts:
        rclpy.shutdown(context=context)


def test_defaults_and_descriptors(node_with):
    node = node_with()
    assert declare_parameters(node, SPECS) == {'rate': 20.0, 'mode': 'wta', 'count': 3}
    descriptor = node.describe_parameter('rate')
    assert descriptor.description == 'a rate (Hz)'
    assert descriptor.floating_point_range[0].from_value == 0.1


def test_a_whole_number_is_taken_for_a_double(node_with):
    assert declare_parameters(node_with('rate:=5'), SPECS)['rate'] == 5.0


@pytest.mark.parametrize('override, name', [('rate:=500.0', 'rate'), ('mode:=greedy', 'mode'),
                                            ('count:=0', 'count')])
def test_a_value_out_of_range_or_choices_is_refused_naming_the_parameter(
        node_with, override, name):
    with pytest.raises(ValueError, match=name):
        declare_parameters(node_with(override), SPECS)


def test_a_bad_choice_set_at_run_time_is_refused(node_with):
    from rclpy.parameter import Parameter
    node = node_with()
    declare_parameters(node, SPECS)
    result = node.set_parameters([Parameter('mode', Parameter.Type.STRING, 'greedy')])[0]
    assert not result.successful and 'mode' in result.reason
