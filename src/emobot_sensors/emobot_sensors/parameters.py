"""The parameters of the virtual sensors: one table for the node and its docs.

Entries carry the fields of emobot_common.ros.params.ParamSpec (name, default,
description, min, max) as plain dicts, so this module stays free of ROS; the node
turns each into a ParamSpec. docs/virtual-sensors.md lists the same table.

Defaults follow the simulator (docs/sim.md): both light sensors read 20 lux
ambient; a food light counts as in view when it adds 50 lux (Simulator.food_in_view),
so Food switches on at 70 lux and off again at 45; inside the home ellipse the
ceiling sensor reads 20 + 400 lux, and Home is set half way, at 220 lux. The
distraction threshold was measured: docs/virtual-sensors.md says how.
"""
from emobot_common.contract import NOMINAL_SPEED

PARAMETERS = (
    dict(name='active_speed_threshold', default=0.1 * NOMINAL_SPEED, min=0.0, max=1.0,
         description='Active when the odometry speed (absolute value) exceeds this (m/s)'),
    dict(name='active_turn_threshold', default=0.15, min=0.0, max=10.0,
         description='Active when the odometry turn rate (absolute value) exceeds this (rad/s)'),
    dict(name='food_on_lux', default=70.0, min=0.0, max=1e6,
         description='Food switches on when the right light sensor reads at least this (lux)'),
    dict(name='food_off_lux', default=45.0, min=0.0, max=1e6,
         description='Food switches off again when the right light sensor reads below this (lux); '
                     'at most food_on_lux (hysteresis)'),
    dict(name='home_lux', default=220.0, min=0.0, max=1e6,
         description='Home when the ceiling light sensor reads at least this (lux)'),
    dict(name='distraction_window', default=1.0, min=0.05, max=60.0,
         description='Length of the window over which the change of the IR readings is measured (s)'),
    dict(name='distraction_threshold', default=0.35, min=0.0, max=1.0,
         description='Distraction when the normalised IR change over the window exceeds this (0..1)'),
)

DEFAULTS = {entry['name']: entry['default'] for entry in PARAMETERS}
