"""The four drives, equations (1)-(4) of the paper with the sign errata fixed.

paper-readings §1: where the printed formulas and the prose disagree, the prose
wins. Each function does one step of Δt seconds with the inputs held constant over
it and returns the new value clamped to [-1, +1] (0 is the balanced state).
"""


def clamp(value: float) -> float:
    return -1.0 if value < -1.0 else 1.0 if value > 1.0 else value


def ramp(value: float, dt: float, rising: bool, rise_time: float, fall_time: float) -> float:
    """Rise by dt/rise_time while `rising`, else fall by dt/fall_time:
    the shape of (1), (3), (4)."""
    return clamp(value + (dt / rise_time if rising else -dt / fall_time))


def fatigue(fa: float, dt: float, active: bool, rise_time: float = 120.0,
            fall_time: float = 40.0) -> float:
    """(1) Fa += Δt/120 s·Active − Δt/40 s·(1 − Active); printed with + on the resting term."""
    return ramp(fa, dt, active, rise_time, fall_time)


def hunger(hu: float, dt: float, food: bool, food_edge: bool, rise_time: float = 60.0,
           food_reduction: float = 2.0 / 3.0, satiety: float = -1.0) -> float:
    """(2) Hu += Δt/60 s·(1 − Food) − 2/3·[a meal].

    Printed with +2/3·Food, which would feed hunger and add it on every tick the light
    is seen; the prose says Food *reduces* hunger by a fixed amount, so it counts once
    per discovery (a rising edge of Food), and only while hunger is above `satiety`:
    a sated robot passing a light does not eat (the default, -1, lets every
    discovery count). While the light is seen hunger holds still.
    """
    meal = food_edge and hu > satiety
    return clamp(hu + (0.0 if food else dt / rise_time) - (food_reduction if meal else 0.0))


def homesickness(ho: float, dt: float, home: bool, rise_time: float = 240.0,
                 fall_time: float = 20.0) -> float:
    """(3) Ho += Δt/240 s·(1 − Home) − Δt/20 s·Home; printed with Home and (Home − 1) swapped."""
    return ramp(ho, dt, not home, rise_time, fall_time)


def curiosity(cu: float, dt: float, distraction: bool, rise_time: float = 60.0,
              fall_time: float = 1.0) -> float:
    """(4) Cu += Δt/60 s·(1 − Distr) − Δt/1 s·Distr; printed with + on the distraction term."""
    return ramp(cu, dt, not distraction, rise_time, fall_time)
