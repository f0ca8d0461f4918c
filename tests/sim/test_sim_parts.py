"""The cmd_vel gate, the marker scene and the benchmark entry point."""
import json
import math

from builtin_interfaces.msg import Time
import pytest
from visualization_msgs.msg import Marker

from emobot_common.drive import ABSURD_FACTOR, CommandGate
from emobot_common.robot_model import load_robot

from emobot_sim import bench
from emobot_sim.markers import scene
from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world

ROBOT = load_robot()


def gate():
    return CommandGate(ROBOT.max_speed, ROBOT.max_turn_rate, timeout=0.5)


def test_gate_holds_the_last_valid_command_and_stops_when_it_is_stale():
    g = gate()
    assert g.command(0.0) == (0.0, 0.0)                   # nothing yet: stand still
    assert g.offer(0.2, 0.1, now=1.0) is None
    assert g.offer(math.nan, 0.0, now=1.2).startswith('not finite')
    assert g.offer(0.0, math.inf, now=1.3).startswith('not finite')
    assert g.offer(ABSURD_FACTOR * ROBOT.max_speed * 1.01, 0.0, now=1.4).startswith('absurd')
    assert g.refused == 3
    assert g.command(1.5) == (0.2, 0.1)                   # held, up to exactly cmd_timeout
    assert g.command(1.51) == (0.0, 0.0)                  # 0.5 s after the last valid one
    # above the limit but not absurd: taken (the drive clips)
    assert g.offer(0.3, 0.0, now=2.0) is None
    assert g.command(2.0) == (0.3, 0.0)


def test_scene_holds_the_whole_picture_after_a_clear():
    sim = Simulator(load_world('default'))
    frame = sim.observe()
    msg = scene(Time(sec=1),
                sim.walls(), sim.world, sim.robot, sim.pose, frame.ranges)
    assert msg.markers[0].action == Marker.DELETEALL
    by_ns = {}
    for m in msg.markers[1:]:
        by_ns.setdefault(m.ns, []).append(m)
        assert m.header.frame_id == 'world'
    assert [m.text for m in by_ns['walls']] == ['outer', 'wall_west', 'wooden_wall', 'wall_east']
    assert len(by_ns['lights']) == 4 and len(by_ns['home']) == 1 and len(by_ns['floor']) == 1
    assert (by_ns['floor'][0].scale.x, by_ns['floor'][0].scale.y) == (4.0, 3.0)
    assert len(by_ns['beams'][0].points) == 2 * 18
    outer = by_ns['walls'][0]
    assert len(outer.points) == len(sim.world.walls[0].points) + 1          # closed
    sim.remove_wall('wooden_wall')
    msg = scene(msg.markers[0].header.stamp, sim.walls(), sim.world, sim.robot, sim.pose,
                frame.ranges)
    assert 'wooden_wall' not in [m.text for m in msg.markers if m.ns == 'walls']


def test_the_benchmark_reports_both_figures(capsys):
    result = bench.measure(sim_seconds=1.0, physics_steps=100)
    assert result['sim_seconds'] == pytest.approx(1.0)
    assert result['num_ir'] == 18 and result['physics_rate'] == 100.0
    assert result['real_time_factor'] > 0 and result['physics_step_us'] > 0
    assert bench.main(['--seconds', '0.5', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['world'] == 'default'
    assert bench.main(['--world', 'nowhere']) == 1
