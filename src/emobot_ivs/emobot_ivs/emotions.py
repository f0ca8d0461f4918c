"""The four emotions, equations (5)-(8), read as rates per second.

As printed, (5)-(8) add a fixed amount per update, so their speed would depend on
the update rate. READING-NOTES.md §2: each right-hand side, decay included, is a
rate per second and is multiplied by Δt / 1 s. The inputs are the drives of the
same update (already stepped); Happiness also takes the new Fear, Anger and Boredom.
The printed signs are kept, including the + of dec_Ha in (8): the prose says
Happiness "raises with time" when the other values are low. Divisors default to
the printed numbers; results are clamped to [-1, +1].
"""
from emobot_ivs.drives import clamp


def _pos2(x: float) -> float:
    """x + |x|: twice the positive part, the paper's way of counting only a value above 0."""
    return x + abs(x)


def fear(fe: float, dt: float, fa: float, ho: float, cu: float, fatigue_divisor: float = 15.0,
         homesickness_divisor: float = 20.0, curiosity_divisor: float = 30.0, decay: float = 0.0) -> float:
    """(5) dFe/dt = Fa/15 + (Ho + |Ho|)/20 + |Cu|/30 − dec_Fe."""
    rate = fa / fatigue_divisor + _pos2(ho) / homesickness_divisor + abs(cu) / curiosity_divisor - decay
    return clamp(fe + dt * rate)


def anger(an: float, dt: float, fa: float, hu: float, ho: float, cu: float, hunger_divisor: float = 10.0,
          homesickness_divisor: float = 35.0, curiosity_divisor: float = 100.0, fatigue_divisor: float = 30.0,
          decay: float = 0.0) -> float:
    """(6) dAn/dt = Hu/10 + Ho/35 + (Cu + |Cu|)/100 − Fa/30 − dec_An."""
    rate = (hu / hunger_divisor + ho / homesickness_divisor + _pos2(cu) / curiosity_divisor
            - fa / fatigue_divisor - decay)
    return clamp(an + dt * rate)


def boredom(bo: float, dt: float, fa: float, hu: float, ho: float, cu: float, divisor: float = 30.0,
            decay: float = 0.0) -> float:
    """(7) dBo/dt = (−Hu − Ho − Cu − Fa)/30 − dec_Bo."""
    return clamp(bo + dt * ((-hu - ho - cu - fa) / divisor - decay))


def happiness(ha: float, dt: float, fa: float, hu: float, ho: float, cu: float, fe: float, an: float, bo: float,
              major_divisor: float = 40.0, minor_divisor: float = 100.0, rise: float = 0.0) -> float:
    """(8) dHa/dt = −((Hu+|Hu|) + (Ho+|Ho|) + 2An + 2Fe)/40 − ((Cu+|Cu|) + (Fa+|Fa|) + 2Bo)/100 + dec_Ha."""
    rate = (-(_pos2(hu) + _pos2(ho) + 2.0 * an + 2.0 * fe) / major_divisor
            - (_pos2(cu) + _pos2(fa) + 2.0 * bo) / minor_divisor + rise)
    return clamp(ha + dt * rate)
