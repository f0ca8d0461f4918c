"""sim_node's lockstep start-up: wait_for_nodes counts a node up once it reads a tick topic."""
import pytest
from rclpy.node import Node

from emobot_common.contract import TOPIC_IVS_STATE
from emobot_common.ros.qos import PIPELINE
from emobot_interfaces.msg import InternalValues

from sim_controller import Controller
from test_sim_node import run_to_end, wander


def test_a_node_that_reads_only_a_pipeline_topic_counts_as_up(ros_env):
    """Like the selector, which has no use_sim_time and reads ivs/state, not /clock:
    the simulator must not wait for its /clock subscription forever."""
    controller = Controller(int(ros_env['ROS_DOMAIN_ID']), wander)
    reader = Node('pipeline_reader', context=controller.context)
    controller.executor.add_node(reader)
    reader.create_subscription(InternalValues, TOPIC_IVS_STATE, lambda msg: None, PIPELINE)
    log = run_to_end(controller, ros_env, lockstep=True, end_time=1.0, start_delay=0.5,
                     wait_for_nodes='pipeline_reader,sim_test_controller')
    assert 'lockstep: starting' in log and 'end_time 1 s reached' in log
    assert sorted(controller.truth) == pytest.approx([k * 0.05 for k in range(21)])
