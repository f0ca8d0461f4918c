"""The reinforcement sources of paper §5.5, plus the periodic punishment of Fig. 11.

Each source turns one tick's observation into a signed reinforcement (reward > 0,
punishment < 0) before weighting; the Selector weights, credits and applies them.
Sources that describe a *condition* (the objective function, the good emotional
state) give a rate per second, multiplied by the tick's Δt, so the learning speed
does not depend on the tick rate; sources that describe an *event* (Food
discovered, a contact, crossing an unwanted emotion threshold, the 30 s timer)
give a fixed amount once per event.

- 'objective': −contact per second in contact, −closeness per second near an
  obstacle (0 at `safe_distance` and beyond, 1 at the rangers' minimum range or
  too close), +forward per second of pure forward motion and −forward per second
  of pure turning: (v/v_nom − |ω|/ω_nom) / (|v|/v_nom + |ω|/ω_nom).
- 'human': the trainer's `reward` messages (queued by the Selector, not here).
- 'events': rising edges of the Food and Home virtual sensors, increments of the
  contact count.
- 'emotion': +1 per second while fear, anger and boredom are below `good_max`
  and happiness at least `good_happiness_min`; −1 each time fear, anger or boredom
  crosses `unwanted_threshold` upwards.
- 'valence': the change of the emotional valence since the last tick,
  V(t) − V(t − Δt) with V = (happiness − fear − anger − boredom)/4 (in [−1, 1]),
  or, for the §6.2 value set (no happiness; every value a need, high = unmet),
  V = −(boredom + curiosity + home_sweet_home + joy + tiredness)/5 (valence()):
  positive while the emotions get better, negative while they get worse. Summed
  over a stretch it is V(end) − V(start), so the signal says which stretch made
  the robot feel better, not how it felt; the Selector credits it by an
  eligibility trace over the last seconds (docs/selector.md, "Credit assignment").
- 'relief': the fall of the emotional intensity since the last tick,
  A(t − Δt) − A(t) with A = (|fear| + |anger| + |boredom| + |happiness|)/4 (in
  [0, 1]) the emotions' mean distance from their neutral 0: positive while the
  emotions calm down, negative while they grow. It treats the emotions as the
  drives are treated, with a set point 0 (the constant parts of eq. 5–8 make each
  emotion 0 on average over balanced drives, docs/ivs.md), and rewards their
  reduction as Keramati & Gutkin's homeostatic reward does for drives. The Selector
  credits it by temporal difference (docs/selector.md, "Credit assignment").
- 'drive_relief': the same fall for the drives, D(t − Δt) − D(t) with
  D = (|fatigue| + |hunger| + |homesickness| + |curiosity|)/4: Keramati & Gutkin's
  drive-reduction reward (2014, eLife 3:e04811), the standard reinforcement-learning
  reading of homeostasis and the baseline the emotions are measured against
  (emotion_learning's `q_learning`). Also credited by temporal difference.
- 'periodic': −1 every `periodic_interval` seconds.
"""
from dataclasses import dataclass
import math
from typing import Optional

import numpy as np

from emobot_common.contract import (
    DRIVES,
    EMOTIONS,
    IR_MIN_RANGE,
    NOMINAL_SPEED,
    NOMINAL_TURN_RATE_DEG,
    SIM62_VALUES,
)
from emobot_common.schema import check, setting

SOURCES = ('objective', 'human', 'events', 'emotion', 'valence', 'relief', 'drive_relief',
           'periodic')
UNWANTED_EMOTIONS = ('fear', 'anger', 'boredom')
NOMINAL_TURN_RATE = math.radians(NOMINAL_TURN_RATE_DEG)


@dataclass
class ReinforcementInput:
    """What one tick offers the learning besides the internal values; None = not available."""
    food: Optional[bool] = None
    home: Optional[bool] = None
    contact_count: Optional[float] = None
    in_contact: Optional[bool] = None
    ranges: Optional[np.ndarray] = None     # metres, REP 117 (+inf nothing seen, -inf too close,
                                            # nan invalid)
    v: Optional[float] = None               # m/s, odometry
    omega: Optional[float] = None           # rad/s, odometry


def reinforcement_input_from(virtual: Optional[dict], contacts: Optional[dict],
                             frame) -> ReinforcementInput:
    """A ReinforcementInput from the stamped snapshots of the graph, each None when not available.

    virtual: the `virtual/state` names → values (food, home as 0/1); contacts: the
    `contacts` snapshot (count, in_contact); frame: a SensorFrame (ranges, v, omega).
    """
    obs = ReinforcementInput()
    if virtual is not None:
        if 'food' in virtual:
            obs.food = virtual['food'] > 0.5
        if 'home' in virtual:
            obs.home = virtual['home'] > 0.5
    if contacts is not None:
        obs.contact_count = contacts.get('count')
        if 'in_contact' in contacts:
            obs.in_contact = contacts['in_contact'] > 0.5
    if frame is not None:
        obs.ranges, obs.v, obs.omega = frame.ranges, frame.v, frame.omega
    return obs


@dataclass
class ReinforcementConfig:
    """The sources' coefficients, and their parameters on the selector node
    (emobot_common.schema)."""
    objective_contact: float = setting(1.0, 'objective: punishment per second in contact')
    objective_closeness: float = setting(1.0, 'objective: punishment per second at closest')
    objective_forward: float = setting(1.0, 'objective: reward per second of pure forward motion')
    safe_distance: float = setting(0.3, "m: obstacles nearer than this are punished (beyond the "
                                   f"rangers' minimum range, {IR_MIN_RANGE} m)",
                                   min=IR_MIN_RANGE + 0.01, max=0.8)
    event_food: float = setting(1.0, 'reinforcement of a Food discovery')
    event_contact: float = setting(-1.0, 'reinforcement of each new contact')
    event_home: float = setting(1.0, 'reinforcement of reaching Home')
    good_max: float = setting(0.25, 'good state: fear, anger, boredom below this',
                              name='emotion_good_max')
    good_happiness_min: float = setting(0.0, 'good state: happiness at least this',
                                        name='emotion_good_happiness_min')
    unwanted_threshold: float = setting(
        0.5, 'punish when fear, anger or boredom crosses this upwards',
        name='emotion_unwanted_threshold')
    periodic_interval: float = setting(30.0, 's between periodic punishments (Fig. 11)', min=0.01)

    def __post_init__(self):
        check(self)


def valence(values: dict) -> Optional[float]:
    """How good the internal state is, in [−1, 1]; None when `values` are of neither value set.

    EMOBOT: (happiness − fear − anger − boredom)/4. The §6.2 set: −(the mean of its five values),
    since each of them is a need that rises in time and falls when met (docs/ivs.md)."""
    if 'happiness' in values and all(name in values for name in UNWANTED_EMOTIONS):
        return (values['happiness'] - sum(values[name] for name in UNWANTED_EMOTIONS)) / 4.0
    if all(name in values for name in SIM62_VALUES):
        return -sum(values[name] for name in SIM62_VALUES) / len(SIM62_VALUES)
    return None


def mean_distance(values: dict, names) -> Optional[float]:
    """The mean of |value| over `names` (their mean distance from the set point 0); None when a
    name is missing (the §6.2 value set has neither EMOBOT's drives nor its emotions)."""
    try:
        return sum(abs(values[name]) for name in names) / len(names)
    except KeyError:
        return None


def closeness(ranges, safe_distance: float) -> float:
    """0 when nothing is nearer than safe_distance, 1 at the minimum range or too close;
    NaN readings ignored.

    The closeness of one reading falls with its distance, so the worst reading is
    the nearest one (plain Python floats: 18 values are too few for numpy)."""
    values = np.asarray(ranges, dtype=float).tolist()
    if -math.inf in values:
        return 1.0
    nearest = min((r for r in values if not math.isnan(r)), default=math.inf)
    return min(1.0, max(0.0, (safe_distance - nearest) / (safe_distance - IR_MIN_RANGE)))


def forward_ratio(v: float, omega: float) -> float:
    """+1 for pure forward motion, −1 for pure turning or backing, 0 when standing
    (or non-finite input)."""
    if not (math.isfinite(v) and math.isfinite(omega)):
        return 0.0
    f, w = v / NOMINAL_SPEED, abs(omega) / NOMINAL_TURN_RATE
    denominator = abs(f) + w
    return (f - w) / denominator if denominator > 1e-6 else 0.0


class ReinforcementSources:
    """The automatic sources; keeps the edge detectors and the periodic timer between ticks."""

    def __init__(self, config: ReinforcementConfig):
        self.config = config
        self.reset()

    def reset(self):
        self._food = None
        self._home = None
        self._contacts = None
        self._unwanted = {}
        self._valence = None
        self._levels = {'intensity': None, 'drive_distance': None}
        self._periodic_next = None

    def state(self) -> dict:
        return {'food': self._food, 'home': self._home, 'contacts': self._contacts,
                'unwanted': dict(self._unwanted), 'valence': self._valence,
                **self._levels, 'periodic_next': self._periodic_next}

    def restore(self, state: dict):
        self._food = state.get('food')
        self._home = state.get('home')
        self._contacts = state.get('contacts')
        self._unwanted = dict(state.get('unwanted') or {})
        self._valence = state.get('valence')
        self._levels = {key: state.get(key) for key in self._levels}
        self._periodic_next = state.get('periodic_next')

    def update(self, t: float, dt: float, values: dict, obs: Optional[ReinforcementInput],
               wanted=SOURCES) -> dict:
        """{source: reinforcement} of this tick, for the sources in `wanted` that have
        something to say.

        A source left out of `wanted` (the Selector leaves out those of weight 0) is
        not computed if it keeps no state (the objective function); the others still
        follow their inputs, so that their edge detectors and timer are where they
        would be, whatever is wanted (for the learner's state and its checkpoints).
        """
        obs = obs or ReinforcementInput()
        out = {}
        if 'objective' in wanted:
            objective = self._objective(dt, obs)
            if objective:
                out['objective'] = objective
        for name, value in (('events', self._events(obs)), ('emotion', self._emotion(dt, values)),
                            ('valence', self._valence_change(values)),
                            ('relief', self._fall('intensity', values, EMOTIONS)),
                            ('drive_relief', self._fall('drive_distance', values, DRIVES)),
                            ('periodic', self._periodic(t))):
            if value and name in wanted:
                out[name] = value
        return out

    def _objective(self, dt, obs):
        c = self.config
        rate = 0.0
        if obs.in_contact is not None:
            rate -= c.objective_contact * float(bool(obs.in_contact))
        if obs.ranges is not None:
            rate -= c.objective_closeness * closeness(obs.ranges, c.safe_distance)
        if obs.v is not None and obs.omega is not None:
            rate += c.objective_forward * forward_ratio(obs.v, obs.omega)
        return rate * dt

    def _events(self, obs):
        c = self.config
        total = 0.0
        if obs.food is not None:
            if obs.food and self._food is False:
                total += c.event_food
            self._food = bool(obs.food)
        if obs.home is not None:
            if obs.home and self._home is False:
                total += c.event_home
            self._home = bool(obs.home)
        if obs.contact_count is not None and math.isfinite(obs.contact_count):
            if self._contacts is not None and obs.contact_count > self._contacts:
                total += c.event_contact * (obs.contact_count - self._contacts)
            self._contacts = float(obs.contact_count)
        return total

    def _emotion(self, dt, values):
        c = self.config
        try:
            happiness = values['happiness']
            unwanted = [values[name] for name in UNWANTED_EMOTIONS]
        except KeyError:
            return 0.0
        total = 0.0
        if all(value < c.good_max for value in unwanted) and happiness >= c.good_happiness_min:
            total += dt
        for name, value in zip(UNWANTED_EMOTIONS, unwanted):
            above = value >= c.unwanted_threshold
            if above and self._unwanted.get(name) is False:
                total -= 1.0
            self._unwanted[name] = above
        return total

    def _valence_change(self, values):
        now = valence(values)
        if now is None:
            return 0.0
        last, self._valence = self._valence, now
        return 0.0 if last is None else now - last

    def _fall(self, key, values, names):
        """How much the mean |value| of `names` fell since the last tick; its level is kept
        as self._levels[key] ('intensity' for the emotions, 'drive_distance' for the drives)."""
        level = mean_distance(values, names)
        if level is None:
            return 0.0
        last, self._levels[key] = self._levels[key], level
        return 0.0 if last is None else last - level

    def _periodic(self, t):
        if self._periodic_next is None:
            self._periodic_next = t + self.config.periodic_interval
            return 0.0
        count = 0
        while t >= self._periodic_next - 1e-9:
            count += 1
            self._periodic_next += self.config.periodic_interval
        return -float(count)
