"""Every parameter of the IVS: one table for the node, the replay tool and the docs.

PARAMETERS is a table of ParamSpecs (emobot_common.param_spec, free of ROS): ivs_node
declares it, and the core and ivs_replay check their values and --set overrides
against it with `resolve` (emobot_common.schema). Defaults of the EMOBOT set are the printed
numbers of equations (1)-(8); the four decays are not given in the paper.
"""
from emobot_common.contract import INTERNAL_VALUES, SIM62_VALUES, VALUE_SET_NAMES
from emobot_common.param_spec import ParamSpec
from emobot_common.schema import resolve as resolve_table

VALUE_SETS = tuple(VALUE_SET_NAMES)

_TIME = dict(min=1e-3, max=1e6)      # seconds; a time constant of 0 would divide by zero
_DIVISOR = dict(min=1e-3, max=1e6)
_DECAY = dict(min=0.0, max=10.0)     # per second


def _time(name, default, what):
    return dict(name=name, default=default, description=f'{what} (s)', **_TIME)


def _divisor(name, default, what):
    return dict(name=name, default=default,
                description=f'divisor of {what} (printed value {default:g})', **_DIVISOR)


BALANCED_MEAN_POSITIVE = 0.125
BALANCED_MEAN_ABS = 0.25
"""E[max(d, 0)] and E[|d|] of a drive spread evenly over the balanced band [-0.5, 0.5]."""
NEUTRAL_DECAY = {
    # The constant part of each decay makes the emotion 0 on average while every drive is spread
    # evenly over the balanced band and the other emotions are 0 (docs/regulation.md): each is the
    # mean of the emotion's drive terms there, from the printed divisors.
    'fear': 2 * BALANCED_MEAN_POSITIVE / 20.0 + BALANCED_MEAN_ABS / 30.0,
    'anger': 2 * BALANCED_MEAN_POSITIVE / 100.0,
    'boredom': 0.0,
    'happiness': 2 * 2 * BALANCED_MEAN_POSITIVE / 40.0 + 2 * 2 * BALANCED_MEAN_POSITIVE / 100.0,
}
RELAXATION_TIME = 6.0
"""s: the time constant of each emotion's relaxation towards 0 (docs/regulation.md measures it)."""


def _relaxation(emotion):
    return dict(name=f'{emotion}_relaxation_time', default=RELAXATION_TIME, min=0.1, max=1e9,
                description=f'{emotion.capitalize()} relaxes towards 0 with this time constant '
                            '(s): the part of its decay that grows with its value, '
                            f'-{emotion}/this per second')


def _initial(prefix, value):
    return dict(name=f'{prefix}{value}_initial', default=0.0, min=-1.0, max=1.0,
                description=f'initial value of {value} (-1..1)')


_ENTRIES = (
    dict(name='value_set', default='emobot', choices=VALUE_SETS,
         description='which internal value set to run: the EMOBOT drives and emotions '
                     '(paper §4) or the five values of the §6.2 simulation'),
    dict(name='update_rate', default=20.0, min=0.1, max=1000.0,
         description='integration rate (Hz): each input interval is integrated in steps of at '
                     'most 1/update_rate s; one ivs/state is published per input whatever the '
                     'rate'),
    # --- drives, eq. (1)-(4) with the errata of paper-readings §1
    _time('fatigue_rise_time', 120.0, 'eq. 1: Fatigue rises by Δt/this while Active'),
    _time('fatigue_fall_time', 40.0, 'eq. 1: Fatigue falls by Δt/this while not Active'),
    _time('hunger_rise_time', 60.0, 'eq. 2: Hunger rises by Δt/this while no Food is seen'),
    dict(name='hunger_food_reduction', default=2.0 / 3.0, min=0.0, max=2.0,
         description='eq. 2: Hunger falls by this on each meal (a rising edge of Food while '
                     'hungry)'),
    dict(name='hunger_satiety', default=0.0, min=-1.0, max=1.0,
         description='eq. 2: a rising edge of Food is a meal only while Hunger is above this '
                     '(-1: always)'),
    _time('homesickness_rise_time', 240.0, 'eq. 3: Homesickness rises by Δt/this away from Home'),
    _time('homesickness_fall_time', 20.0, 'eq. 3: Homesickness falls by Δt/this at Home'),
    _time('curiosity_rise_time', 60.0, 'eq. 4: Curiosity rises by Δt/this without Distraction'),
    _time('curiosity_fall_time', 1.0, 'eq. 4: Curiosity falls by Δt/this while Distraction'),
    # --- emotions, eq. (5)-(8) as rates per second (paper-readings §2)
    _divisor('fear_fatigue_divisor', 15.0, 'Fatigue in eq. 5'),
    _divisor('fear_homesickness_divisor', 20.0, 'Ho + abs(Ho) in eq. 5'),
    _divisor('fear_curiosity_divisor', 30.0, 'abs(Cu) in eq. 5'),
    dict(name='fear_decay', default=NEUTRAL_DECAY['fear'],
         description='constant part of dec_Fe of eq. 5 (per second)', **_DECAY),
    _relaxation('fear'),
    _divisor('anger_hunger_divisor', 10.0, 'Hunger in eq. 6'),
    _divisor('anger_homesickness_divisor', 35.0, 'Homesickness in eq. 6'),
    _divisor('anger_curiosity_divisor', 100.0, 'Cu + abs(Cu) in eq. 6'),
    _divisor('anger_fatigue_divisor', 30.0, 'Fatigue in eq. 6'),
    dict(name='anger_decay', default=NEUTRAL_DECAY['anger'],
         description='constant part of dec_An of eq. 6 (per second)', **_DECAY),
    _relaxation('anger'),
    _divisor('boredom_divisor', 30.0, '(-Hu - Ho - Cu - Fa) in eq. 7'),
    dict(name='boredom_decay', default=NEUTRAL_DECAY['boredom'],
         description='constant part of dec_Bo of eq. 7 (per second)', **_DECAY),
    _relaxation('boredom'),
    _divisor('happiness_major_divisor', 40.0,
             'the Hunger, Homesickness, Anger, Fear term of eq. 8'),
    _divisor('happiness_minor_divisor', 100.0, 'the Curiosity, Fatigue, Boredom term of eq. 8'),
    dict(name='happiness_decay', default=NEUTRAL_DECAY['happiness'],
         description='constant part of dec_Ha of eq. 8 (per second); added, as printed', **_DECAY),
    _relaxation('happiness'),
    *(_initial('', value) for value in INTERNAL_VALUES),
    # --- the §6.2 value set (docs/ivs.md gives the equations)
    _time('sim62_boredom_rise_time', 60.0, '§6.2 Boredom rises by Δt/this without Distraction'),
    _time('sim62_boredom_fall_time', 5.0, '§6.2 Boredom falls by Δt/this while Distraction'),
    _time('sim62_curiosity_rise_time', 90.0, '§6.2 Curiosity rises by Δt/this unless exploring'),
    _time('sim62_curiosity_fall_time', 3.0,
          '§6.2 Curiosity falls by Δt/this while exploring (Active and Distraction)'),
    _time('sim62_home_sweet_home_rise_time', 240.0,
          '§6.2 Home sweet Home rises by Δt/this while moving away from Home'),
    _time('sim62_home_sweet_home_fall_time', 20.0,
          '§6.2 Home sweet Home falls by Δt/this at Home'),
    _time('sim62_joy_rise_time', 60.0, '§6.2 Joy rises by Δt/this while no Food light is seen'),
    dict(name='sim62_joy_food_reduction', default=2.0 / 3.0, min=0.0, max=2.0,
         description='§6.2 Joy falls by this on each rising edge of Food (the special sensory '
                     'pattern)'),
    _time('sim62_tiredness_rise_time', 120.0, '§6.2 Tiredness rises by Δt/this while Active'),
    _time('sim62_tiredness_fall_time', 40.0, '§6.2 Tiredness falls by Δt/this while not Active'),
    *(_initial('sim62_', value) for value in SIM62_VALUES),
)

PARAMETERS = tuple(ParamSpec(**entry, read_only=True) for entry in _ENTRIES)
DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}


def resolve(overrides: dict) -> dict:
    """All parameters, defaults overridden by `overrides` ({name: value or text});
    every value checked."""
    return resolve_table(PARAMETERS, overrides)
