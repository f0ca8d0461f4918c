"""All the cores of the EMOBOT graph in one process, in the order of the tick protocol.

Per control tick k (docs/interfaces.md, "The tick protocol"), with no DDS between them:
  1. the simulator's SensorFrame of stamp t_k               (emobot_sim.simulator.Simulator)
  2. the virtual sensors of that frame                      (emobot_sensors.virtual_sensors)
  3. the IVS, Δt from the stamps                            (emobot_ivs.ivs.TickIntegrator)
  4. the selector: internal values + observation (built by emobot_selector.reinforcement
     .reinforcement_input_from, as the node does) → behaviour (emobot_selector.selector.Selector,
     or anything with the same step(t, values, obs) method, e.g. the Q-learning baseline)
  5. the behaviour bank: frame + the selection's weights → cmd_vel
     (emobot_behaviours.bank.BehaviourBank; the selector's `weights()` as the node publishes them,
     one-hot for a selector without it)
  6. the simulator holds that command for one control period and senses tick k+1.
Each core is the one its node calls, so an experiment here measures the same
controller the node graph runs. With `as_graph` the cores get each frame as the
nodes receive it (emobot_common.sensor_frame.as_carried: the stamp through a ROS
stamp, the ranges in float32): then a seed gives exactly the path of a lockstep run
of the node graph (tests/integration/test_graph_matches_closed_loop.py).
`Metrics` collects what the experiments report.
"""
from dataclasses import dataclass
import math

from emobot_common.contract import DRIVES, EMOTIONS
from emobot_common.robot_model import load_robot
from emobot_common.sensor_frame import as_carried

from emobot_behaviours.bank import BehaviourBank
from emobot_ivs.ivs import InternalValueSystem, TickIntegrator
from emobot_ivs.value_sets import Inputs
from emobot_selector.reinforcement import (
    UNWANTED_EMOTIONS,
    ReinforcementConfig,
    reinforcement_input_from,
)
from emobot_sensors.virtual_sensors import SNAPSHOT_NAMES, VirtualSensors
from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world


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
    active: bool = True     # the virtual sensors of the tick
    distraction: bool = False
    x: float = 0.0          # ground truth position of the tick (world frame, m), for coverage
    y: float = 0.0


class ClosedLoop:
    """`robot`: a robot description (contract.ROBOTS name, path or RobotModel; None: the EMOBOT
    robot); `value_set`: the IVS's value set (None: the `value_set` of ivs_params, by default
    emobot). The selector gets the internal values of that set by name."""

    def __init__(self, selector, world: str = 'default', seed: int = 0, ivs_params: dict = None,
                 sensor_params: dict = None, gains: dict = None, controller: str = 'switch_before',
                 noise: bool = True, as_graph: bool = False, robot=None, value_set: str = None):
        robot = robot if robot is not None and not isinstance(robot, str) else load_robot(robot)
        self.sim = Simulator(load_world(world), robot=robot, seed=seed, noise=noise)
        self.virtual = VirtualSensors(sensor_params)
        if value_set is not None:
            ivs_params = dict(ivs_params or {}, value_set=value_set)
        self.ivs = TickIntegrator(InternalValueSystem(ivs_params))
        self.names = self.ivs.ivs.names
        self.selector = selector
        mixes = getattr(getattr(selector, 'config', None), 'controller', None)
        if mixes is not None and (mixes == 'mix') != (controller == 'mix'):
            raise ValueError(
                f"the bank's controller is {controller!r} but the selector's is {mixes!r}: "
                'graded weights and the mix go together')
        self.bank = BehaviourBank(robot=self.sim.robot, seed=seed, controller=controller,
                                  gains=gains)
        self.as_graph = as_graph
        self.frame = self.sim.observe()
        self.ticks = 0

    def tick(self) -> Tick:
        frame = as_carried(self.frame) if self.as_graph else self.frame
        reading = self.virtual.update(frame)
        values, _ = self.ivs.on_input(
            frame.stamp, Inputs(reading.active, reading.food, reading.home, reading.distraction))
        named = dict(zip(self.names, values))
        # The observation as the selector node builds it: from virtual/state, contacts, the frame.
        obs = reinforcement_input_from(
            dict(zip(SNAPSHOT_NAMES, reading.snapshot())),
            {'count': float(self.sim.contacts), 'in_contact': float(self.sim.in_contact)}, frame)
        behaviour = self.selector.step(frame.stamp, named, obs)
        weights = getattr(self.selector, 'weights', None)
        command = self.bank.step(frame, {behaviour: 1.0} if weights is None else
                                 dict(zip(self.selector.layout.behaviours, weights().tolist())))
        self.frame = self.sim.step(command.v, command.omega)
        self.ticks += 1
        x, y, _ = self.sim.pose
        return Tick(frame.stamp, named, behaviour, reading.food, reading.home, self.sim.contacts,
                    command.v, command.omega, reading.active, reading.distraction, x, y)

    def run(self, duration: float, on_tick=None):
        """Tick until `duration` simulated seconds have passed; on_tick(tick) after each."""
        if not (math.isfinite(duration) and duration >= 0.0):
            raise ValueError(f'duration must be a finite number >= 0, got {duration}')
        end = self.sim.time + duration - 1e-9
        while self.sim.time < end:
            tick = self.tick()
            if on_tick is not None:
                on_tick(tick)


BALANCED = 0.5
"""A drive is balanced on a tick if |drive| < BALANCED: out of the very-low and very-high boxes."""
SATURATED = 0.95
"""An emotion is saturated on a tick when |emotion| >= SATURATED: at (or next to) its clamp."""


class Metrics:
    """Running sums over ticks: how well the loop regulates itself (homeostasis) and
    how it behaves.

    `summary(period)` gives, over the ticks added:
    - mean_abs_drive: the mean over ticks of the mean |drive| of the four drives, and
      mean_abs_by_drive: the mean |drive| of each;
    - balanced_fraction: per drive, the fraction of ticks with |drive| < BALANCED;
    - saturated_fraction: per emotion, the fraction of ticks with |emotion| >= SATURATED;
    - good_emotion_fraction: ticks in the selector's good emotional state (fear, anger and boredom
      below good_max, happiness at least good_happiness_min: emobot_selector.reinforcement);
    - food_per_hour, home_visits_per_hour: rising edges of the Food and Home virtual sensors;
    - rest_fraction: ticks on which the robot was not Active (Fatigue falls, eq. 1);
    - switches_per_minute: changes of the selected behaviour;
    - contacts_per_hour: contact events of the simulator;
    - behaviour_fraction: the share of ticks of each behaviour.
    """

    def __init__(self, good: ReinforcementConfig = None):
        good = good or ReinforcementConfig()
        self.good_max, self.good_happiness_min = good.good_max, good.good_happiness_min
        self.ticks = 0
        self.abs_by_drive = dict.fromkeys(DRIVES, 0.0)
        self.balanced = dict.fromkeys(DRIVES, 0)
        self.saturated = dict.fromkeys(EMOTIONS, 0)
        self.good = 0
        self.food = self.home = self.rest = self.switches = 0
        self._last = None
        self._contacts0 = None
        self.contacts = 0
        self.behaviours = {}

    def add(self, tick: Tick):
        values, last = tick.values, self._last
        if last is None:
            self._contacts0 = tick.contacts
        self.ticks += 1
        for name in DRIVES:
            self.abs_by_drive[name] += abs(values[name])
            self.balanced[name] += abs(values[name]) < BALANCED
        for name in EMOTIONS:
            self.saturated[name] += abs(values[name]) >= SATURATED
        self.good += (all(values[name] < self.good_max for name in UNWANTED_EMOTIONS)
                      and values['happiness'] >= self.good_happiness_min)
        if last is not None:
            self.food += tick.food and not last.food
            self.home += tick.home and not last.home
            self.switches += tick.behaviour != last.behaviour
        self.rest += not tick.active
        self.contacts = tick.contacts - self._contacts0
        self.behaviours[tick.behaviour] = self.behaviours.get(tick.behaviour, 0) + 1
        self._last = tick

    def summary(self, period: float) -> dict:
        if self.ticks == 0:
            raise ValueError('no ticks recorded')
        n, hours = self.ticks, self.ticks * period / 3600.0
        return {'mean_abs_drive': sum(self.abs_by_drive.values()) / len(DRIVES) / n,
                'mean_abs_by_drive': {k: total / n for k, total in self.abs_by_drive.items()},
                'balanced_fraction': {k: c / n for k, c in self.balanced.items()},
                'saturated_fraction': {k: c / n for k, c in self.saturated.items()},
                'good_emotion_fraction': self.good / n,
                'food_per_hour': self.food / hours,
                'home_visits_per_hour': self.home / hours,
                'rest_fraction': self.rest / n,
                'switches_per_minute': self.switches / (hours * 60.0),
                'contacts_per_hour': self.contacts / hours,
                'behaviour_fraction': {k: c / n for k, c in sorted(self.behaviours.items())}}
