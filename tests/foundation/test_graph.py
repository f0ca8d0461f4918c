"""Which nodes a run starts, with which parameters (the runner's pure part)."""
import pytest

from emobot_common.contract import RECORDER_MAX_LAG

from emobot_bringup.graph import RunOptions, build_graph, ros_args


def by_name(nodes):
    return {node.name: node for node in nodes}


def test_a_simulated_run_starts_the_contract_nodes_recorder_first_and_source_last():
    nodes = build_graph(RunOptions(bag='/tmp/b'))
    assert [n.name for n in nodes] == ['recorder', 'behaviours', 'selector', 'ivs',
                                       'virtual_sensors', 'sim']
    # Simulated time only for the nodes that read their clock; the others use their inputs' stamps.
    assert {n.name for n in nodes if n.params.get('use_sim_time')} == {'recorder', 'behaviours'}
    assert 'use_sim_time' not in nodes[-1].params   # the simulator is the clock


def test_max_speed_means_lockstep_for_the_simulator_and_the_stepped_nodes():
    nodes = by_name(build_graph(RunOptions(speed='max', duration=30, seed=7)))
    assert nodes['sim'].params['lockstep'] and nodes['behaviours'].params['lockstep']
    assert nodes['selector'].params['lockstep']
    assert nodes['sim'].params['end_time'] == 30.0
    assert (nodes['sim'].params['wait_for_nodes']
            == 'recorder,behaviours,selector,ivs,virtual_sensors')
    assert {nodes[n].params['seed'] for n in ('sim', 'behaviours', 'selector')} == {7}


def test_a_recorded_lockstep_run_paces_the_simulator_by_the_recorder_and_no_other_run_does():
    assert (by_name(build_graph(RunOptions(speed='max')))['sim'].params['max_recorder_lag']
            == RECORDER_MAX_LAG > 0)
    for options in (RunOptions(speed='max', record=False), RunOptions(speed='1'),
                    RunOptions(speed='8')):
        assert 'max_recorder_lag' not in by_name(build_graph(options))['sim'].params, options


def test_the_controller_goes_to_the_behaviours_and_the_selector_together():
    nodes = by_name(build_graph(RunOptions(controller='mix')))
    assert (nodes['behaviours'].params['controller'] == nodes['selector'].params['controller']
            == 'mix')
    # unset: the nodes' default
    assert not any('controller' in n.params for n in build_graph(RunOptions()))
    with pytest.raises(ValueError, match='--controller'):
        build_graph(RunOptions(controller='blend'))


def test_a_factor_is_passed_as_the_simulator_speed():
    nodes = by_name(build_graph(RunOptions(speed='4', record=False)))
    assert 'recorder' not in nodes
    assert nodes['sim'].params['speed'] == 4.0 and nodes['sim'].params['lockstep'] is False


@pytest.mark.parametrize('speed', ['0', '-1', 'fast'])
def test_a_bad_speed_is_refused(speed):
    with pytest.raises(ValueError, match='--speed'):
        build_graph(RunOptions(speed=speed))


def test_the_hardware_driver_replaces_the_simulator_and_there_is_no_sim_time():
    nodes = by_name(build_graph(RunOptions(driver='hardware', port='/dev/ttyACM3', speed='max')))
    assert 'sim' not in nodes
    assert nodes['driver'].params['port'] == '/dev/ttyACM3'
    assert not any(n.params.get('use_sim_time', False) for n in nodes.values())
    # the driver refuses sim time explicitly
    assert nodes['driver'].params['use_sim_time'] is False
    assert nodes['behaviours'].params['lockstep'] is False


def test_ros_args_spell_parameters_as_ros2_run_expects():
    node = build_graph(RunOptions(speed='max', record=False))[0]
    args = ros_args(node, params_file='/tmp/p.yaml')
    assert args[0] == '--ros-args'
    assert '-p' in args and 'lockstep:=true' in args and 'use_sim_time:=true' in args
    assert args[-2:] == ['--params-file', '/tmp/p.yaml']


def test_the_foxglove_view_comes_after_the_source_which_does_not_wait_for_it():
    nodes = build_graph(RunOptions(bag='/tmp/b', foxglove_port=8765))
    assert [n.name for n in nodes][-2:] == ['sim', 'foxglove_bridge']
    assert by_name(nodes)['foxglove_bridge'].params == {'port': 8765}
    assert 'foxglove_bridge' not in by_name(nodes)['sim'].params['wait_for_nodes']
    assert 'foxglove_bridge' not in [n.name for n in build_graph(RunOptions(bag='/tmp/b'))]


def test_the_robot_and_the_value_set_go_to_the_nodes_that_use_them():
    nodes = by_name(build_graph(RunOptions(robot='five_sensor', value_set='sim62', speed='max')))
    assert nodes['sim'].params['robot'] == nodes['behaviours'].params['robot'] == 'five_sensor'
    assert nodes['ivs'].params == {'value_set': 'sim62'}
    selector = nodes['selector'].params
    assert selector['policy'] == 'neural' and selector['axes'][2] == 'home_sweet_home'
    assert len(selector['behaviours']) == 12
    assert '-p' in ros_args(nodes['selector']) and \
        'axes:=[boredom,curiosity,home_sweet_home,joy,tiredness]' in ros_args(nodes['selector'])
    default = by_name(build_graph(RunOptions()))
    assert not any('robot' in n.params or 'value_set' in n.params or 'axes' in n.params
                   for n in default.values())
    with pytest.raises(ValueError, match='--value-set'):
        build_graph(RunOptions(value_set='sim63'))
