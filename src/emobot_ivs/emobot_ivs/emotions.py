"""The four emotions, equations (5)-(8), read as rates per second, each relaxing towards 0.

As printed, (5)-(8) add a fixed amount per update, so their speed would depend on
the update rate: each right-hand side is read as a rate per second and multiplied
by Δt / 1 s (docs/paper-readings.md). The inputs are the drives of the same update
(already stepped); Happiness also takes the new Fear, Anger and Boredom.

The decays dec_Fe, dec_An, dec_Bo, dec_Ha are not given. Each is read as a
relaxation towards 0, value / τ, plus an optional constant part (0 by default;
the + of dec_Ha in (8) is kept as printed for it). With a constant decay alone an
emotion is a pure integrator of its drive terms and runs to a clamp and stays
there; relaxing, it follows its drive terms over the last τ seconds and is 0 when
every drive is balanced (docs/regulation.md). Divisors default to the printed
numbers; results are clamped to [-1, +1].
"""
import math

from emobot_ivs.drives import clamp


def _pos2(x: float) -> float:
    """x + |x|: twice the positive part, the paper's way of counting only a value above 0."""
    return x + abs(x)


def _relax(value: float, dt: float, rate: float, relaxation_time: float) -> float:
    """One step of dX/dt = rate − X/τ, exact for the rate held over dt
    (so stable at any dt), clamped."""
    if dt == 0.0 or math.isinf(relaxation_time):
        return clamp(value + dt * rate)
    target = rate * relaxation_time
    return clamp(target + (value - target) * math.exp(-dt / relaxation_time))


def fear(fe: float, dt: float, fa: float, ho: float, cu: float, fatigue_divisor: float = 15.0,
         homesickness_divisor: float = 20.0, curiosity_divisor: float = 30.0, decay: float = 0.0,
         relaxation_time: float = math.inf) -> float:
    """(5) dFe/dt = Fa/15 + (Ho + |Ho|)/20 + |Cu|/30 − dec_Fe, dec_Fe = decay + Fe/τ."""
    rate = (fa / fatigue_divisor + _pos2(ho) / homesickness_divisor + abs(cu) / curiosity_divisor
            - decay)
    return _relax(fe, dt, rate, relaxation_time)


def anger(an: float, dt: float, fa: float, hu: float, ho: float, cu: float,
          hunger_divisor: float = 10.0, homesickness_divisor: float = 35.0,
          curiosity_divisor: float = 100.0, fatigue_divisor: float = 30.0, decay: float = 0.0,
          relaxation_time: float = math.inf) -> float:
    """(6) dAn/dt = Hu/10 + Ho/35 + (Cu + |Cu|)/100 − Fa/30 − dec_An, dec_An = decay + An/τ."""
    rate = (hu / hunger_divisor + ho / homesickness_divisor + _pos2(cu) / curiosity_divisor
            - fa / fatigue_divisor - decay)
    return _relax(an, dt, rate, relaxation_time)


def boredom(bo: float, dt: float, fa: float, hu: float, ho: float, cu: float,
            divisor: float = 30.0, decay: float = 0.0, relaxation_time: float = math.inf) -> float:
    """(7) dBo/dt = (−Hu − Ho − Cu − Fa)/30 − dec_Bo, dec_Bo = decay + Bo/τ."""
    return _relax(bo, dt, (-hu - ho - cu - fa) / divisor - decay, relaxation_time)


def happiness(ha: float, dt: float, fa: float, hu: float, ho: float, cu: float, fe: float,
              an: float, bo: float, major_divisor: float = 40.0, minor_divisor: float = 100.0,
              rise: float = 0.0, relaxation_time: float = math.inf) -> float:
    """(8) dHa/dt = −((Hu+|Hu|) + (Ho+|Ho|) + 2An + 2Fe)/40 − ((Cu+|Cu|) + (Fa+|Fa|) + 2Bo)/100
    + dec_Ha, dec_Ha = rise − Ha/τ (the constant part added, as printed)."""
    rate = (-(_pos2(hu) + _pos2(ho) + 2.0 * an + 2.0 * fe) / major_divisor
            - (_pos2(cu) + _pos2(fa) + 2.0 * bo) / minor_divisor + rise)
    return _relax(ha, dt, rate, relaxation_time)
