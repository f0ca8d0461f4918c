"""The robot and world of the real-valued simulation (paper §6.2, Fig. 7): five rangers, three
front and two rear, in a room of arbitrarily shaped obstacles; the bank runs the 12 primitives of
§6.2 on them."""
import math

import numpy as np
import pytest

from emobot_common.contract import NUM_IR, ROBOTS, SIM62_BEHAVIOURS
from emobot_common.robot_model import load_robot, robot_path
from emobot_common.sensor_frame import FrameAssembler

from emobot_behaviours.bank import BehaviourBank
from emobot_behaviours.primitives import NEEDS_SIDES
from emobot_experiments.realvalued import free_cells
from emobot_sim.simulator import Simulator
from emobot_sim.world import World, load_world

FIVE = load_robot('five_sensor')


def test_the_robots_are_selectable_by_name():
    assert ROBOTS == ('emobot', 'five_sensor')
    assert len(load_robot('emobot').ir) == NUM_IR == len(load_robot().ir)
    assert load_robot(robot_path('five_sensor')) == FIVE
    with pytest.raises(ValueError, match="robot 'six_sensor': not a shipped robot"):
        load_robot('six_sensor')


def test_three_rangers_look_ahead_and_two_behind():
    headings = sorted(round(math.degrees(p.heading), 6) for p in FIVE.ir)
    assert len(FIVE.ir) == 5
    assert [h for h in headings if abs(h) < 90] == [-30.0, 0.0, 30.0]
    assert [h for h in headings if abs(h) >= 90] == [180.0, 180.0]
    assert all(p.x > 0 for p in FIVE.ir if abs(p.heading) < 1.0) and \
        all(p.x < 0 for p in FIVE.ir if abs(p.heading) > 3.0)
    # the same body, drive and sensor kind as the EMOBOT robot: only the rangers differ
    emobot = load_robot('emobot')
    assert (FIVE.length, FIVE.width, FIVE.max_speed, FIVE.max_turn_rate, FIVE.ir_max_range) == \
        (emobot.length, emobot.width, emobot.max_speed, emobot.max_turn_rate, emobot.ir_max_range)


def test_the_simulator_reads_five_ranges_at_the_right_distances():
    """Facing a wall 0.5 m ahead of the front rangers and 1 m behind the rear ones: the centre
    front ranger reads 0.5 m, the ±30° ones 0.5/cos 30°, the rear ones nothing (beyond 0.8 m)."""
    doc = {'name': 'box', 'size': [4.0, 2.0],
           'walls': [{'id': 'outer', 'closed': True, 'points': [[0, 0], [4, 0], [4, 2], [0, 2]]}],
           'lights': [], 'home': {'x': 0.5, 'y': 0.5, 'rx': 0.2, 'ry': 0.2, 'lux': 400.0},
           'start': {'x': 4.0 - 0.01 - 0.5 - 0.225, 'y': 1.0, 'yaw': 0.0}}
    sim = Simulator(World.from_dict(doc), robot='five_sensor', noise=False)
    ranges = sim.observe().ranges
    assert ranges.shape == (5,)
    assert ranges[0] == pytest.approx(0.5, abs=0.005)
    assert ranges[1] == pytest.approx(0.5 / math.cos(math.radians(30)), abs=0.06)
    assert ranges[4] == pytest.approx(ranges[1], abs=1e-6)
    assert ranges[2] == math.inf and ranges[3] == math.inf


def test_the_fig7_world_has_several_obstacles_and_a_home():
    world = load_world('obstacles')
    obstacles = [wall for wall in world.walls[1:] if wall.closed]
    assert len(obstacles) >= 5
    assert len({len(wall.points) for wall in obstacles}) >= 4  # arbitrarily shaped: not all alike
    assert world.home.rx > 0 and world.lights
    Simulator(world, robot='five_sensor')  # the start pose is clear of every wall
    free = free_cells(world, 0.25)
    assert 0.6 < free.mean() < 0.95
    # a cell inside the triangle is not free, one in the open middle is
    assert not free[int(1.55 / 0.25), int(1.1 / 0.25)] and free[int(2.1 / 0.25), int(1.9 / 0.25)]


def test_the_bank_of_the_five_sensor_robot_has_the_twelve_primitives_and_no_wall_followers():
    bank = BehaviourBank(robot=FIVE, seed=1)
    assert set(SIM62_BEHAVIOURS) <= set(bank.ids)
    assert not set(NEEDS_SIDES) & set(bank.ids)
    assert set(NEEDS_SIDES) <= set(BehaviourBank(seed=1).ids)      # the EMOBOT robot keeps them
    assert (bank.step(_frame(bank, 5), {'wall_follow_left': 1.0}).error
            == "unknown behaviour id 'wall_follow_left'")


def _frame(bank, count):
    from emobot_common.sensor_frame import SensorFrame
    return SensorFrame(stamp=0.0, ranges=np.full(count, math.inf))


@pytest.mark.parametrize('behaviour', SIM62_BEHAVIOURS)
def test_each_primitive_moves_the_five_sensor_robot_without_touching_a_wall(behaviour):
    sim = Simulator(load_world('obstacles'), robot='five_sensor', seed=2)
    bank = BehaviourBank(robot=sim.robot, seed=2)
    frame, start, statuses = sim.observe(), sim.pose, set()
    for _ in range(400):                                           # 20 s
        command = bank.step(frame, {behaviour: 1.0})
        assert command.error is None
        statuses.add(command.status.split(' [')[0])
        frame = sim.step(command.v, command.omega)
    moved = (math.hypot(sim.pose[0] - start[0], sim.pose[1] - start[1])
             + abs(sim.pose[2] - start[2]))
    if behaviour == 'sit_and_rest':
        assert moved < 1e-3
    elif statuses != {f'{behaviour}: done'}:  # the searches end at once when free / seen
        assert moved > 0.05, (behaviour, moved, statuses)
    assert sim.contacts == 0, statuses


def test_the_frame_assembler_completes_a_tick_of_five_rangers():
    assembler = FrameAssembler(num_ir=5)
    for i in range(5):
        assert assembler.add_range(1.0, i, 0.1 * (i + 1)) is None
    assert assembler.add_light(1.0, 'right', 20.0) is None
    assert assembler.add_light(1.0, 'ceiling', 20.0) is None
    frame = assembler.add_odom(1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert frame is not None and np.allclose(frame.ranges, [0.1, 0.2, 0.3, 0.4, 0.5])
