"""The two internal value sets: the EMOBOT drives and emotions, and the paper's §6.2 set.

A value set names its values (the snapshot order) and does one step of Δt seconds
from the binary virtual sensors, with the inputs held constant over the step. The
Food reduction is passed as `food_edge`, true on the one step that starts a
discovery. The §6.2 equations are this project's reading of the paper's prose;
docs/ivs.md gives them with the reasoning.
"""
from dataclasses import dataclass

from emobot_common.contract import INTERNAL_VALUES

from emobot_ivs import drives as d, emotions as e
from emobot_ivs.parameters import SIM62_VALUES


@dataclass(frozen=True)
class Inputs:
    active: bool
    food: bool
    home: bool
    distraction: bool


def emobot_step(values, dt: float, x: Inputs, food_edge: bool, p: dict) -> tuple:
    """Drives first (1)-(4), then the emotions from the new drives;
    Fear, Anger, Boredom before Happiness."""
    fa, hu, ho, cu, fe, an, bo, ha = values
    fa = d.fatigue(fa, dt, x.active, p['fatigue_rise_time'], p['fatigue_fall_time'])
    hu = d.hunger(hu, dt, x.food, food_edge, p['hunger_rise_time'], p['hunger_food_reduction'],
                  p['hunger_satiety'])
    ho = d.homesickness(ho, dt, x.home, p['homesickness_rise_time'], p['homesickness_fall_time'])
    cu = d.curiosity(cu, dt, x.distraction, p['curiosity_rise_time'], p['curiosity_fall_time'])
    fe = e.fear(fe, dt, fa, ho, cu, p['fear_fatigue_divisor'], p['fear_homesickness_divisor'],
                p['fear_curiosity_divisor'], p['fear_decay'], p['fear_relaxation_time'])
    an = e.anger(an, dt, fa, hu, ho, cu, p['anger_hunger_divisor'],
                 p['anger_homesickness_divisor'], p['anger_curiosity_divisor'],
                 p['anger_fatigue_divisor'], p['anger_decay'], p['anger_relaxation_time'])
    bo = e.boredom(bo, dt, fa, hu, ho, cu, p['boredom_divisor'], p['boredom_decay'],
                   p['boredom_relaxation_time'])
    ha = e.happiness(ha, dt, fa, hu, ho, cu, fe, an, bo, p['happiness_major_divisor'],
                     p['happiness_minor_divisor'], p['happiness_decay'],
                     p['happiness_relaxation_time'])
    return fa, hu, ho, cu, fe, an, bo, ha


def sim62_step(values, dt: float, x: Inputs, food_edge: bool, p: dict) -> tuple:
    """The §6.2 values from the same four virtual sensors (docs/ivs.md, 'The §6.2 value set')."""
    bo, cu, hh, jo, ti = values
    exploring = x.active and x.distraction
    bo = d.ramp(bo, dt, not x.distraction, p['sim62_boredom_rise_time'],
                p['sim62_boredom_fall_time'])
    cu = d.ramp(cu, dt, not exploring, p['sim62_curiosity_rise_time'],
                p['sim62_curiosity_fall_time'])
    if x.home:
        hh = d.clamp(hh - dt / p['sim62_home_sweet_home_fall_time'])
    elif x.active:
        hh = d.clamp(hh + dt / p['sim62_home_sweet_home_rise_time'])
    jo = d.hunger(jo, dt, x.food, food_edge, p['sim62_joy_rise_time'],
                  p['sim62_joy_food_reduction'])
    ti = d.ramp(ti, dt, x.active, p['sim62_tiredness_rise_time'], p['sim62_tiredness_fall_time'])
    return bo, cu, hh, jo, ti


@dataclass(frozen=True)
class ValueSet:
    name: str
    names: tuple
    initial_prefix: str
    step: object

    def initial(self, p: dict) -> tuple:
        return tuple(p[f'{self.initial_prefix}{name}_initial'] for name in self.names)


VALUE_SETS = {
    'emobot': ValueSet('emobot', INTERNAL_VALUES, '', emobot_step),
    'sim62': ValueSet('sim62', SIM62_VALUES, 'sim62_', sim62_step),
}
