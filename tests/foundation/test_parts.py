"""The parts of a split graph: what each announces, and why two do not make one graph."""
import pytest

from emobot_bringup import parts
from emobot_bringup.graph import RunOptions


def announced(nodes, params_file=None, **options):
    return parts.announcement('host:1', nodes, RunOptions(**options), params_file)


def test_parts_with_the_same_options_and_their_own_nodes_agree(tmp_path):
    robot = announced(['sim', 'ivs', 'virtual_sensors'], speed='max', duration=60.0)
    # the duration, bag and ports belong to the part whose node uses them
    controller = announced(['selector', 'behaviours', 'recorder'], speed='max',
                           bag=str(tmp_path / 'bag'), foxglove_port=9000)
    assert parts.disagreements(robot, controller) == []
    assert robot['nodes'] == ['ivs', 'sim', 'virtual_sensors']
    assert parts.decode(parts.encode(robot)) == robot


def test_each_option_that_shapes_the_graph_is_named_with_both_values():
    mine = announced(['sim'], seed=0, world='default', record=True)
    theirs = announced(['sim', 'selector'], seed=3, world='open_room', record=True)
    assert parts.disagreements(mine, theirs) == [
        'both start sim', "world: 'default' here, 'open_room' there", 'seed: 0 here, 3 there']
    assert parts.disagreements(announced(['ivs']), announced(['sim'], record=False)) == [
        'record: True here, False there']


def test_the_params_files_are_compared_by_content(tmp_path):
    one, same, other = tmp_path / 'one.yaml', tmp_path / 'same.yaml', tmp_path / 'other.yaml'
    one.write_text('/**:\n  ros__parameters:\n    seed: 4\n')
    same.write_text(one.read_text())
    other.write_text('/**:\n  ros__parameters:\n    seed: 5\n')
    assert parts.disagreements(announced(['sim'], str(one)), announced(['ivs'], str(same))) == []
    for theirs in (announced(['ivs'], str(other)), announced(['ivs'])):
        assert parts.disagreements(announced(['sim'], str(one)), theirs) == [
            '--params-file: not the same file content (or a file on one side only)']


def test_what_is_not_an_announcement_is_refused():
    for text in ('[]', '{"part": "a"}', '{"part": 1, "nodes": [], "options": {}}'):
        with pytest.raises(ValueError, match='not an announcement'):
            parts.decode(text)
    with pytest.raises(ValueError):
        parts.decode('not json')
