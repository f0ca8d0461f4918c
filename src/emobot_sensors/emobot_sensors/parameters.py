"""The parameters of the virtual sensors: one table for the node and its docs.

PARAMETERS is a table of ParamSpecs (emobot_common.param_spec, free of ROS): the node
declares it, VirtualSensors checks its values against it (emobot_common.schema.resolve),
and docs/virtual-sensors.md lists the same table.

Defaults follow the simulator (docs/sim.md): both light sensors read 20 lux
ambient; a food light counts as in view when it adds 50 lux (Simulator.food_in_view),
so Food switches on at 70 lux and off again at 45; inside the home ellipse the
ceiling sensor reads 20 + 400 lux, and Home switches on half way, at 220 lux, and
off at 120. The hysteresis bands and the novelty detector's settings were measured
in the closed loop: docs/regulation.md.
"""
from emobot_common.param_spec import ParamSpec


def _switch(sensor, unit, on, off, top, reading_on, reading_off):
    """The on and off levels of one of the switches with hysteresis
    (virtual_sensors.Hysteresis)."""
    label = sensor.capitalize()
    return (dict(name=f'{sensor}_on_{unit}', default=on, min=0.0, max=top,
                 description=f'{label} switches on when {reading_on}'),
            dict(name=f'{sensor}_off_{unit}', default=off, min=0.0, max=top,
                 description=f'{label} switches off again when {reading_off}; '
                             f'at most {sensor}_on_{unit}'))


_ENTRIES = (
    *_switch('active', 'level', 0.10, 0.05, 2.0,
             'the motion level (the larger of |v| / 0.2 m/s and |omega| / 96 deg/s, from '
             'odometry) reaches this',
             'the motion level falls below this'),
    *_switch('food', 'lux', 70.0, 45.0, 1e6, 'the right light sensor reads at least this (lux)',
             'the right light sensor reads below this (lux)'),
    *_switch('home', 'lux', 220.0, 120.0, 1e6,
             'the ceiling light sensor reads at least this (lux)',
             'the ceiling light sensor reads below this (lux)'),
    *_switch('distraction', 'level', 1.0, 0.7, 1e3,
             'the novelty of the sensor pattern (its distance to the nearest pattern remembered), '
             'in units of the habituated threshold, reaches this',
             'the novelty falls below this'),
    dict(name='distraction_memory', default=30.0, min=0.1, max=3600.0,
         description='How long a sensor pattern is remembered, s: a scene seen again within '
                     'this is not novel'),
    dict(name='distraction_interval', default=0.5, min=0.05, max=60.0,
         description='How often the sensor pattern is stored in the memory, s'),
    dict(name='distraction_light_weight', default=0.4, min=0.0, max=0.5,
         description='Weight of each light sensor (right, ceiling) in the novelty; the 18 IR '
                     'rangers share the rest equally'),
    dict(name='distraction_share', default=0.02, min=1e-3, max=0.5,
         description='Share of the ticks the habituated novelty detector lets distract, in the '
                     'long run'),
    dict(name='distraction_habituation', default=300.0, min=1.0, max=1e5,
         description='Time constant of the habituation of the novelty detector, s'),
    dict(name='distraction_floor', default=0.05, min=1e-4, max=1.0,
         description='The novelty of sensor noise: the habituated threshold never goes below it'),
)

PARAMETERS = tuple(ParamSpec(**entry, read_only=True) for entry in _ENTRIES)
DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}
