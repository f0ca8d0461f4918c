"""The launch files for a system ROS 2 (src/emobot_bringup/launch) are the graph `run` starts.

`launch` is not installed with the wheels, so the files are read as data: the
XML of each names, in order, the nodes emobot_bringup.graph.build_graph gives for
its options, with the same packages, executables, names and parameters, and
uses only the elements and attributes of the ROS 2 launch XML front end.
"""
import os
import xml.etree.ElementTree as ET

import pytest

from emobot_bringup import launch_file
from emobot_bringup.graph import RunOptions, build_graph

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAUNCH_DIR = os.path.join(ROOT, 'src', 'emobot_bringup', 'launch')
KNOWN = {'launch': set(), 'arg': {'name', 'default', 'description'},
         'node': {'pkg', 'exec', 'name', 'output'}, 'param': {'name', 'value'}}


def test_the_shipped_files_are_what_the_graph_gives():
    shipped = sorted(name for name in os.listdir(LAUNCH_DIR) if name.endswith('.launch.xml'))
    assert shipped == sorted(launch_file.FILES)
    for name, text in launch_file.launch_files().items():
        with open(os.path.join(LAUNCH_DIR, name), encoding='utf-8') as stream:
            assert stream.read() == text, (
                f'{name} is stale: python3 -m emobot_bringup.launch_file '
                'src/emobot_bringup/launch')


def substituted(text, arguments):
    for name, value in arguments.items():
        text = text.replace(f'$(var {name})', value)
    assert '$(' not in text, text
    return text


@pytest.mark.parametrize('name', sorted(launch_file.FILES))
@pytest.mark.parametrize('seed, world', [(None, None), ('3', 'open_room')])
def test_a_launch_file_starts_the_nodes_of_the_graph(name, seed, world):
    root = ET.parse(os.path.join(LAUNCH_DIR, name)).getroot()
    assert root.tag == 'launch'
    for element in root.iter():
        assert (element.tag in KNOWN
                and set(element.attrib) <= KNOWN[element.tag]), (element.tag, element.attrib)
    arguments = {arg.get('name'): arg.get('default') for arg in root.findall('arg')}
    given = {key: value for key, value in (('seed', seed), ('world', world)) if value is not None}
    arguments.update(given)
    options = launch_file.FILES[name][1]
    expected = build_graph(
        RunOptions(speed=options.speed, seed=int(arguments['seed']), world=arguments['world']))
    nodes = root.findall('node')
    assert [(n.get('pkg'), n.get('exec'), n.get('name')) for n in nodes] == [
        (spec.package, spec.executable, spec.name) for spec in expected]
    for node, spec in zip(nodes, expected):
        params = {p.get('name'): substituted(p.get('value'), arguments)
                  for p in node.findall('param')}
        assert params == {key: launch_file._text(value)
                          for key, value in spec.params.items() if value is not None}


def test_the_lockstep_file_is_lockstep_and_the_other_real_time():
    lockstep = ET.parse(os.path.join(LAUNCH_DIR, 'emobot_lockstep.launch.xml')).getroot()
    real_time = ET.parse(os.path.join(LAUNCH_DIR, 'emobot.launch.xml')).getroot()
    sim_params = lambda root: {p.get('name'): p.get('value')  # noqa: E731
                               for p in root.find("node[@name='sim']")}
    assert (sim_params(lockstep)['lockstep'] == 'true'
            and 'max_recorder_lag' in sim_params(lockstep))
    assert (sim_params(real_time)['lockstep'] == 'false'
            and 'max_recorder_lag' not in sim_params(real_time))


def test_the_generator_writes_the_files(tmp_path):
    assert launch_file.main([str(tmp_path)]) == 0
    assert sorted(os.listdir(tmp_path)) == sorted(launch_file.FILES)
    assert launch_file.main([]) == 2


def test_the_build_installs_them():
    share = os.path.join(ROOT, 'install', 'emobot_bringup', 'share', 'emobot_bringup', 'launch')
    if not os.path.isdir(os.path.join(ROOT, 'install', 'emobot_bringup')):
        pytest.skip('workspace not built (scripts/emobot test builds it)')
    assert sorted(os.listdir(share)) == sorted(launch_file.FILES)
