"""Small worlds built in code for the simulator tests."""
from emobot_sim.world import World


def room(width=12.0, height=6.0, start=(1.0, 3.0, 0.0), walls=(), lights=(), floor_friction=0.8):
    """A rectangular room [0, width] x [0, height]; start yaw in degrees; extra walls as dicts."""
    return World.from_dict({
        'name': 'test_room', 'size': [width, height], 'floor_friction': floor_friction,
        'walls': [{'id': 'outer', 'closed': True,
                   'points': [[0, 0], [width, 0], [width, height], [0, height]]}] + list(walls),
        'lights': list(lights),
        'home': {'x': width - 1.0, 'y': height - 1.0, 'rx': 0.3, 'ry': 0.2, 'lux': 400.0},
        'start': {'x': start[0], 'y': start[1], 'yaw': start[2]},
    })


def one_wall(start=(0.0, 0.5, -90.0)):
    """A single straight wall along y = 0 (its surface at y = 0.01), nothing else in reach."""
    return World.from_dict({
        'name': 'one_wall', 'size': [20.0, 20.0],
        'walls': [{'id': 'wall', 'points': [[-10.0, 0.0], [10.0, 0.0]]}],
        'lights': [],
        'home': {'x': 5.0, 'y': 5.0, 'rx': 0.3, 'ry': 0.2, 'lux': 400.0},
        'start': {'x': start[0], 'y': start[1], 'yaw': start[2]},
    })
