"""All the cores of the EMOBOT graph in one process, in the order of the tick protocol.

Per control tick k (docs/interfaces.md, "The tick protocol"), with no DDS between them:
  1. the simulator's SensorFrame of stamp t_k               (emobot_sim.simulator.Simulator)
  2. the virtual sensors of that frame                      (emobot_sensors.virtual_sensors)
  3. the IVS, Δt from the stamps                            (emobot_ivs.ivs.TickIntegrator)
  4. the selector: internal values + observation (built by emobot_selector.reinforcement
     .observation_from, as the node does) → behaviour (emobot_selector.selector.Selector,
     or anything with the same step(t, values, obs) method, e.g. the Q-learning baseline)
  5. the behaviour bank: frame + one-hot weights → cmd_vel  (emobot_behaviours.bank.BehaviourBank)
  6. the simulator holds that command for one control period and senses tick k+1.
Each core is the one its node calls, so an experiment here measures the same
controller the node graph runs. `Metrics` collects what the experiments report.
"""
from dataclasses import dataclass
import math

from emobot_common.contract import DRIVES, INTERNAL_VALUES
from emobot_ivs.ivs import InternalValueSystem, TickIntegrator
from emobot_ivs.value_sets import Inputs
from emobot_selector.reinforcement import UNWANTED_EMOTIONS, ReinforcementConfig, observation_from
from emobot_sensors.parameters import DEFAULTS as SENSOR_DEFAULTS
from emobot_sensors.virtual_sensors import SNAPSHOT_NAMES, VirtualSensors
from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world
from emobot_behaviours.bank import BehaviourBank


@dataclass
class Tick:
    stamp: float
    values: dict            # internal values by name
    behaviour: str
    food: bool
    home: bool
    contacts: int           # cumulative contact count of the simulator
    v: float                # the command sent
    omega: float


class ClosedLoop:
    def __init__(self, selector, world: str = 'default', seed: int = 0, ivs_params: dict = None,
                 sensor_params: dict = None, gains: dict = None, controller: str = 'switch_before',
                 noise: bool = True):
        self.sim = Simulator(load_world(world), seed=seed, noise=noise)
        self.virtual = VirtualSensors(dict(SENSOR_DEFAULTS, **(sensor_params or {})))
        self.ivs = TickIntegrator(InternalValueSystem(ivs_params))
        self.names = self.ivs.ivs.names
        if tuple(self.names) != INTERNAL_VALUES:
            raise ValueError(f'the closed loop runs the EMOBOT value set, not {self.names}')
        self.selector = selector
        self.bank = BehaviourBank(robot=self.sim.robot, seed=seed, controller=controller, gains=gains)
        self.frame = self.sim.observe()
        self.ticks = 0

    def tick(self) -> Tick:
        frame = self.frame
        reading = self.virtual.update(frame)
        values, _ = self.ivs.on_input(frame.stamp, Inputs(reading.active, reading.food, reading.home,
                                                          reading.distraction))
        named = dict(zip(self.names, values))
        # The observation as the selector node builds it from virtual/state, contacts and the frame.
        obs = observation_from(dict(zip(SNAPSHOT_NAMES, reading.snapshot())),
                               {'count': float(self.sim.contacts), 'in_contact': float(self.sim.in_contact)}, frame)
        behaviour = self.selector.step(frame.stamp, named, obs)
        command = self.bank.step(frame, {behaviour: 1.0})
        self.frame = self.sim.step(command.v, command.omega)
        self.ticks += 1
        return Tick(frame.stamp, named, behaviour, reading.food, reading.home, self.sim.contacts,
                    command.v, command.omega)

    def run(self, duration: float, on_tick=None):
        """Tick until `duration` simulated seconds have passed; on_tick(tick) after each."""
        if not (math.isfinite(duration) and duration >= 0.0):
            raise ValueError(f'duration must be a finite number >= 0, got {duration}')
        end = self.sim.time + duration - 1e-9
        while self.sim.time < end:
            tick = self.tick()
            if on_tick is not None:
                on_tick(tick)


class Metrics:
    """Running sums over ticks for the comparison of policies (emotion_learning)."""

    def __init__(self, good: ReinforcementConfig = None):
        good = good or ReinforcementConfig()
        self.good_max, self.good_happiness_min = good.good_max, good.good_happiness_min
        self.ticks = 0
        self.abs_drive = 0.0
        self.good = 0
        self.food = 0
        self._food = None
        self._contacts0 = None
        self.contacts = 0
        self.start = self.end = None
        self.behaviours = {}

    def add(self, tick: Tick):
        if self.start is None:
            self.start, self._contacts0 = tick.stamp, tick.contacts
        self.end = tick.stamp
        self.ticks += 1
        self.abs_drive += sum(abs(tick.values[name]) for name in DRIVES) / len(DRIVES)
        # the selector's "good emotional state" (emobot_selector.reinforcement, source 'emotion')
        self.good += (all(tick.values[name] < self.good_max for name in UNWANTED_EMOTIONS)
                      and tick.values['happiness'] >= self.good_happiness_min)
        if tick.food and self._food is False:
            self.food += 1
        self._food = tick.food
        self.contacts = tick.contacts - self._contacts0
        self.behaviours[tick.behaviour] = self.behaviours.get(tick.behaviour, 0) + 1

    def summary(self, period: float) -> dict:
        hours = self.ticks * period / 3600.0
        if self.ticks == 0:
            raise ValueError('no ticks recorded')
        return {'mean_abs_drive': self.abs_drive / self.ticks,
                'food_per_hour': self.food / hours,
                'contacts_per_hour': self.contacts / hours,
                'good_emotion_fraction': self.good / self.ticks,
                'behaviour_fraction': {k: n / self.ticks for k, n in sorted(self.behaviours.items())}}
