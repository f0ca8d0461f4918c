"""The parameters of the virtual sensors: one table for the node and its docs.

Entries carry the fields of emobot_common.ros.params.ParamSpec (name, default,
description, min, max) as plain dicts, so this module stays free of ROS; the node
turns each into a ParamSpec. docs/virtual-sensors.md lists the same table.

Defaults follow the simulator (docs/sim.md): both light sensors read 20 lux
ambient; a food light counts as in view when it adds 50 lux (Simulator.food_in_view),
so Food switches on at 70 lux and off again at 45; inside the home ellipse the
ceiling sensor reads 20 + 400 lux, and Home switches on half way, at 220 lux, and
off at 120. The hysteresis bands and the novelty detector's settings were measured
in the closed loop: docs/regulation.md.
"""
PARAMETERS = (
    dict(name='active_on_level', default=0.10, min=0.0, max=2.0,
         description='Active switches on when the motion level (the larger of |v| / 0.2 m/s and '
                     '|omega| / 96 deg/s, from odometry) reaches this'),
    dict(name='active_off_level', default=0.05, min=0.0, max=2.0,
         description='Active switches off again when the motion level falls below this; at most active_on_level'),
    dict(name='food_on_lux', default=70.0, min=0.0, max=1e6,
         description='Food switches on when the right light sensor reads at least this (lux)'),
    dict(name='food_off_lux', default=45.0, min=0.0, max=1e6,
         description='Food switches off again when the right light sensor reads below this (lux); '
                     'at most food_on_lux'),
    dict(name='home_on_lux', default=220.0, min=0.0, max=1e6,
         description='Home switches on when the ceiling light sensor reads at least this (lux)'),
    dict(name='home_off_lux', default=120.0, min=0.0, max=1e6,
         description='Home switches off again when the ceiling light sensor reads below this (lux); '
                     'at most home_on_lux'),
    dict(name='distraction_on_level', default=1.0, min=0.0, max=1e3,
         description='Distraction switches on when the novelty of the sensor pattern (its distance to the '
                     'nearest pattern remembered), in units of the habituated threshold, reaches this'),
    dict(name='distraction_off_level', default=0.7, min=0.0, max=1e3,
         description='Distraction switches off again when the novelty falls below this; at most distraction_on_level'),
    dict(name='distraction_memory', default=30.0, min=0.1, max=3600.0,
         description='How long a sensor pattern is remembered, s: a scene seen again within this is not novel'),
    dict(name='distraction_interval', default=0.5, min=0.05, max=60.0,
         description='How often the sensor pattern is stored in the memory, s'),
    dict(name='distraction_light_weight', default=0.4, min=0.0, max=0.5,
         description='Weight of each light sensor (right, ceiling) in the novelty; the 18 IR rangers share '
                     'the rest equally'),
    dict(name='distraction_share', default=0.02, min=1e-3, max=0.5,
         description='Share of the ticks the habituated novelty detector lets distract, in the long run'),
    dict(name='distraction_habituation', default=300.0, min=1.0, max=1e5,
         description='Time constant of the habituation of the novelty detector, s'),
    dict(name='distraction_floor', default=0.05, min=1e-4, max=1.0,
         description='The novelty of sensor noise: the habituated threshold never goes below it'),
)

DEFAULTS = {entry['name']: entry['default'] for entry in PARAMETERS}
