"""selector_node: the action selection of the EMOBOT graph (tick protocol step 4).

Thin ROS layer over emobot_selector.selector.Selector: it declares the parameters,
pairs each `ivs/state` with the learning inputs of the same stamp (TickStage, the
tick protocol), calls Selector.step and publishes the decision and the introspection topics.
docs/selector.md lists every topic and parameter.
"""
from array import array
import json
import time

import numpy as np
from rclpy.node import Node
from std_msgs.msg import Float32, Float32MultiArray, MultiArrayDimension, String
from std_srvs.srv import Trigger

from emobot_common import contract
from emobot_common.contract import (
    DRIVES,
    INTERNAL_VALUES,
    LEVELS,
    TOPIC_BEHAVIOUR,
    TOPIC_CONTACTS,
    TOPIC_IVS_STATE,
    TOPIC_REWARD,
    TOPIC_SELECTION,
    TOPIC_SELECTOR_BOX,
    TOPIC_SELECTOR_MATRIX,
    TOPIC_SELECTOR_MATRIX_INFO,
    TOPIC_VIRTUAL_STATE,
)
from emobot_common.log_budget import LogBudget
from emobot_common.ros.convert import (
    contacts_values,
    internal_values,
    selection_msg,
    stamp_to_sec,
    virtual_values,
)
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import LATCHED_PUB, PIPELINE, SENSOR_SUB
from emobot_common.ros.sensors import SENSOR_INPUT_PARAM, SensorSubscriber
from emobot_common.ros.spin import StartupError, main_for
from emobot_common.tick_protocol import TickStage
from emobot_interfaces.msg import Contacts, InternalValues, Selection, VirtualSensors

from emobot_selector.matrix import DEFAULT_BEHAVIOURS
from emobot_selector.reinforcement import SOURCES, ReinforcementConfig, reinforcement_input_from
from emobot_selector.selection import RULES
from emobot_selector.selector import DEFAULT_WEIGHTS, INITS, POLICIES, Selector, SelectorConfig

LEARNING_INPUTS = ('virtual', 'contacts', 'frame')
_R = ReinforcementConfig()
_C = SelectorConfig()

PARAMS = [
    ParamSpec('seed', 0, 'seed of the selection and initialisation random generators', min=0,
              max=contract.SEED_MAX, read_only=True),
    ParamSpec('lockstep', False, 'wait for every learning input of a stamp before deciding (tick protocol)',
              read_only=True),
    ParamSpec('learning_inputs', list(LEARNING_INPUTS),
              'stamped inputs paired with ivs/state: virtual (virtual/state), contacts, frame (IR + odom)',
              read_only=True),
    ParamSpec('axes', list(DRIVES), 'internal values spanning the matrix, outermost first', read_only=True),
    ParamSpec('behaviours', list(DEFAULT_BEHAVIOURS), 'canonical ids the selector chooses from', read_only=True),
    ParamSpec('policy', _C.policy, 'matrix (paper 5.4-5.6) or neural (MLP, paper 5.8)', choices=POLICIES,
              read_only=True),
    ParamSpec('init', _C.init, 'file: matrix_file (Fig. 10 if empty); random: uniform in [init_low, init_high]',
              choices=INITS, read_only=True),
    ParamSpec('matrix_file', _C.matrix_file, 'assignment CSV or priority JSON to start from ("" = Fig. 10)',
              read_only=True),
    ParamSpec('assigned_priority', _C.assigned_priority, 'priority of the behaviour an assignment gives a box',
              read_only=True),
    ParamSpec('unassigned_priority', _C.unassigned_priority, 'priority of the other behaviours of a box',
              read_only=True),
    ParamSpec('init_low', _C.init_low, 'lower end of the random initial priorities (Fig. 11: 95)', read_only=True),
    ParamSpec('init_high', _C.init_high, 'upper end of the random initial priorities (Fig. 11: 100)',
              read_only=True),
    ParamSpec('rule', _C.rule, 'selection rule', choices=RULES, read_only=True),
    ParamSpec('controller', _C.controller, "the behaviours' controller (paper §5.2): with mix, `selection` carries "
              "each behaviour's share under the selection rule instead of one-hot weights",
              choices=contract.CONTROLLERS, read_only=True),
    ParamSpec('temperature', _C.temperature, 'softmax temperature (priority units)', min=1e-6, read_only=True),
    ParamSpec('reward_step', _C.reward_step, 'priority increase per unit of weighted reward', min=0.0,
              read_only=True),
    ParamSpec('punish_step', _C.punish_step, 'priority decrease per unit of weighted punishment', min=0.0,
              read_only=True),
    ParamSpec('priority_min', _C.priority_min, 'priorities are clamped to [priority_min, priority_max]',
              read_only=True),
    ParamSpec('priority_max', _C.priority_max, 'upper clamp of the priorities', read_only=True),
    ParamSpec('credit_delay', _C.credit_delay, 's: a reinforcement goes to the pair active this long before',
              min=0.0, max=60.0, read_only=True),
    ParamSpec('current_credit', list(_C.current_credit), 'sources credited to the current pair instead',
              read_only=True),
    ParamSpec('trace_credit', list(_C.trace_credit), 'sources credited to every pair by its eligibility trace',
              read_only=True),
    ParamSpec('trace_tau', _C.trace_tau, 's: time constant of the eligibility trace', min=1e-3, max=3600.0,
              read_only=True),
    ParamSpec('credit_spread', _C.credit_spread,
              'level steps: a credit reaches the neighbouring boxes, weighted exp(-d^2/2 sigma^2) (0 = paper)',
              min=0.0, max=10.0, read_only=True),
    *[ParamSpec(f'weight_{name}', DEFAULT_WEIGHTS[name], f'weight of the {name} reinforcement source',
                read_only=True) for name in SOURCES],
    ParamSpec('objective_contact', _R.objective_contact, 'objective: punishment per second in contact',
              read_only=True),
    ParamSpec('objective_closeness', _R.objective_closeness, 'objective: punishment per second at closest',
              read_only=True),
    ParamSpec('objective_forward', _R.objective_forward, 'objective: reward per second of pure forward motion',
              read_only=True),
    ParamSpec('safe_distance', _R.safe_distance, 'm: obstacles nearer than this are punished', min=0.11, max=0.8,
              read_only=True),
    ParamSpec('event_food', _R.event_food, 'reinforcement of a Food discovery', read_only=True),
    ParamSpec('event_contact', _R.event_contact, 'reinforcement of each new contact', read_only=True),
    ParamSpec('event_home', _R.event_home, 'reinforcement of reaching Home', read_only=True),
    ParamSpec('emotion_good_max', _R.good_max, 'good state: fear, anger, boredom below this', read_only=True),
    ParamSpec('emotion_good_happiness_min', _R.good_happiness_min, 'good state: happiness at least this',
              read_only=True),
    ParamSpec('emotion_unwanted_threshold', _R.unwanted_threshold,
              'punish when fear, anger or boredom crosses this upwards', read_only=True),
    ParamSpec('periodic_interval', _R.periodic_interval, 's between periodic punishments (Fig. 11)', min=0.01,
              read_only=True),
    ParamSpec('min_dwell', _C.min_dwell, 's a decision is held before the next one', min=0.0, max=60.0,
              read_only=True),
    ParamSpec('hysteresis', _C.hysteresis, 'a level is kept until the value is this far beyond it (0 = paper)',
              min=0.0, max=0.25, read_only=True),
    ParamSpec('reward_bound', _C.reward_bound, 'human rewards are clipped to +-this', min=1e-6, read_only=True),
    ParamSpec('hidden', _C.hidden, 'neural: hidden units (0 = perceptron)', min=0, max=1024, read_only=True),
    ParamSpec('learning_rate', _C.learning_rate, 'neural: gradient step size', min=1e-9, read_only=True),
    ParamSpec('discount_tau', _C.discount_tau, 'neural: s, time constant of the temporal discount', min=1e-6,
              read_only=True),
    ParamSpec('discount_window', _C.discount_window, 'neural: s of decisions a reinforcement reaches', min=0.0,
              read_only=True),
    ParamSpec('checkpoint_path', _C.checkpoint_path, 'state file; loaded at start when present ("" = none)',
              read_only=True),
    ParamSpec('checkpoint_interval', _C.checkpoint_interval, 's of stamp time between checkpoints', min=1e-3,
              read_only=True),
    SENSOR_INPUT_PARAM,
    ParamSpec('matrix_period', 1.0, 's of stamp time between selector/matrix snapshots', min=1e-3,
              read_only=True),
]


def strings(p: dict, name: str) -> tuple:
    """A string-array parameter; `name:=[]` on the command line arrives without a type, as None."""
    return tuple(p[name] or ())


def config_from(p: dict) -> SelectorConfig:
    reinforcement = ReinforcementConfig(
        objective_contact=p['objective_contact'], objective_closeness=p['objective_closeness'],
        objective_forward=p['objective_forward'], safe_distance=p['safe_distance'],
        event_food=p['event_food'], event_contact=p['event_contact'], event_home=p['event_home'],
        good_max=p['emotion_good_max'], good_happiness_min=p['emotion_good_happiness_min'],
        unwanted_threshold=p['emotion_unwanted_threshold'], periodic_interval=p['periodic_interval'])
    return SelectorConfig(
        axes=strings(p, 'axes'), behaviours=strings(p, 'behaviours'), policy=p['policy'], init=p['init'],
        matrix_file=p['matrix_file'], assigned_priority=p['assigned_priority'],
        unassigned_priority=p['unassigned_priority'], init_low=p['init_low'], init_high=p['init_high'],
        rule=p['rule'], temperature=p['temperature'], reward_step=p['reward_step'],
        punish_step=p['punish_step'], priority_min=p['priority_min'], priority_max=p['priority_max'],
        credit_delay=p['credit_delay'], current_credit=strings(p, 'current_credit'),
        trace_credit=strings(p, 'trace_credit'), trace_tau=p['trace_tau'], credit_spread=p['credit_spread'],
        weights={name: p[f'weight_{name}'] for name in SOURCES}, reinforcement=reinforcement,
        min_dwell=p['min_dwell'], hysteresis=p['hysteresis'], reward_bound=p['reward_bound'],
        hidden=p['hidden'],
        learning_rate=p['learning_rate'], discount_tau=p['discount_tau'], discount_window=p['discount_window'],
        checkpoint_path=p['checkpoint_path'], checkpoint_interval=p['checkpoint_interval'],
        controller=p['controller'])


class SelectorNode(LeanEntities, Node):
    def __init__(self):
        super().__init__('selector')
        p = declare_parameters(self, PARAMS)
        inputs = strings(p, 'learning_inputs')
        for name in inputs:
            if name not in LEARNING_INPUTS:
                raise StartupError(f'learning_inputs: {name!r} is not one of {list(LEARNING_INPUTS)}')
        if p['weight_objective'] == 0.0:
            # The sensor frame feeds only the objective function: with its weight 0 its
            # subscription would cost a callback per tick for nothing.
            inputs = tuple(name for name in inputs if name != 'frame')
        try:
            self.selector = Selector(config_from(p), p['seed'])
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        self.layout = self.selector.layout
        self.matrix_period = p['matrix_period']
        self._matrix_at = None
        self._latched = None
        self.stage = TickStage(('ivs',) + inputs, trigger='ivs', lockstep=p['lockstep'])
        self._level_index = {name: i for i, name in enumerate(LEVELS)}

        self.pub_selection = self.create_publisher(Selection, TOPIC_SELECTION, PIPELINE)
        self.pub_behaviour = self.create_publisher(String, TOPIC_BEHAVIOUR, LATCHED_PUB)
        self.pub_box = self.create_publisher(String, TOPIC_SELECTOR_BOX, PIPELINE)
        self.pub_matrix = self.create_publisher(Float32MultiArray, TOPIC_SELECTOR_MATRIX, PIPELINE)
        self.pub_info = self.create_publisher(String, TOPIC_SELECTOR_MATRIX_INFO, LATCHED_PUB)

        self.create_subscription(InternalValues, TOPIC_IVS_STATE, self._on_ivs, PIPELINE)
        if 'virtual' in inputs:
            self.create_subscription(VirtualSensors, TOPIC_VIRTUAL_STATE, self._on_virtual, PIPELINE)
        if 'contacts' in inputs:
            self.create_subscription(Contacts, TOPIC_CONTACTS, self._on_contacts, SENSOR_SUB)
        if 'frame' in inputs:
            self.sensors = SensorSubscriber(self, lambda frame: self._add('frame', frame.stamp, frame),
                                            source=p['sensor_input'])
        self._reward_log = LogBudget()      # every bad reward is shown, up to 5 per 5 s
        self.create_subscription(Float32, TOPIC_REWARD, self._on_reward, PIPELINE)
        self.create_service(Trigger, '~/save', self._on_save)
        self.create_service(Trigger, '~/reset', self._on_reset)

        self.pub_info.publish(String(data=json.dumps({
            'axes': list(self.layout.axes), 'levels': list(LEVELS), 'behaviours': list(self.layout.behaviours)})))
        self._publish_matrix()
        source = self.selector.restored_from
        self.get_logger().info(f'{p["policy"]} selector over {list(self.layout.axes)} '
                               f'({self.layout.n_boxes} boxes, {len(self.layout.behaviours)} behaviours), rule '
                               f'{p["rule"]}' + (f', continuing from {source} (stamp {self.selector.resume_stamp})'
                                                  if source else ''))

    # --- inputs ----------------------------------------------------------------------
    def _on_ivs(self, msg):
        try:
            values = internal_values(msg)
        except ValueError as exc:
            self.get_logger().warning(f'{exc}: ignored', throttle_duration_sec=5.0)
            return
        self._add('ivs', stamp_to_sec(msg.header.stamp), values)

    def _on_virtual(self, msg):
        self._add('virtual', stamp_to_sec(msg.header.stamp), virtual_values(msg))

    def _on_contacts(self, msg):
        self._add('contacts', stamp_to_sec(msg.header.stamp), contacts_values(msg))

    def _add(self, stream, stamp, value):
        answer = self.stage.offer(stream, stamp, value, self._tick)
        if answer is not None and answer.repeat:
            self._publish_selection(answer.value, answer.stamp)   # a repeated stamp: the same answer, no learning

    def _on_reward(self, msg):
        last = self.selector.decision
        used = self.selector.reward(last.stamp if last else 0.0, msg.data)
        if used is not None and used == msg.data:
            return
        held = self._reward_log.take(time.monotonic())
        if held is None:
            return
        text = f'dropped a non-finite reward ({msg.data})' if used is None else f'reward {msg.data} clipped to {used}'
        self.get_logger().warning(text + LogBudget.suffix(held))

    # --- the tick --------------------------------------------------------------------
    def _tick(self, stamp, inputs):
        """Tick `stamp` (called once per stamp by the TickStage): decide, publish, return the Decision."""
        last = self.selector.decision
        values = {name: value for name, value in inputs['ivs'].items() if name in INTERNAL_VALUES}
        restarts = self.selector.clock_restarts
        try:
            self.selector.step(stamp, values, reinforcement_input_from(inputs.get('virtual'), inputs.get('contacts'),
                                                                       inputs.get('frame')))
            if self.selector.clock_restarts != restarts:
                self.get_logger().warning(f'time went back from {last.stamp:.3f} to {stamp:.3f} s: keeping the '
                                          'matrix, starting history, dwell and timers again')
                self._matrix_at = None
        except ValueError as exc:
            self.get_logger().warning(f'ivs/state at {stamp:.3f}: {exc}; keeping the last decision',
                                      throttle_duration_sec=5.0)
            if last is not None:
                self._publish_selection(last, stamp)
            return None
        decision = self.selector.decision
        self._publish_selection(decision, stamp)
        if decision.behaviour != self._latched:           # also the first after a restart from a checkpoint
            self._latched = decision.behaviour
            self.pub_behaviour.publish(String(data=decision.behaviour))
        # Introspection for plots and bags: built only when someone listens.
        if self.pub_box.get_subscription_count():
            self.pub_box.publish(String(data=decision.box_label))
        if self._matrix_at is None or stamp - self._matrix_at >= self.matrix_period - 1e-9:
            self._matrix_at = stamp
            self._publish_matrix()
        return decision

    def _publish_selection(self, decision, stamp):
        """`selection` for tick `stamp`: the weights (Selector.weights: one-hot, or the shares for the mix), the
        chosen id, the box and its priorities."""
        levels = [self._level_index[level] for level in self.layout.box_levels(decision.box)]
        self.pub_selection.publish(selection_msg(stamp, self.layout.behaviours, self.selector.weights(decision),
                                                 decision.behaviour, self.layout.axes, levels, decision.priorities))

    def _publish_matrix(self):
        """The whole matrix, to those who listen (a plot, the recorder); nobody else reads it."""
        if not self.pub_matrix.get_subscription_count():
            return
        matrix = self.selector.matrix()
        msg = Float32MultiArray()
        boxes, behaviours = matrix.shape
        msg.layout.dim = [MultiArrayDimension(label='box', size=boxes, stride=boxes * behaviours),
                          MultiArrayDimension(label='behaviour', size=behaviours, stride=behaviours)]
        # array('f') goes into the message as it is; a list is checked element by element.
        msg.data = array('f', np.asarray(matrix, dtype=np.float32).tobytes())
        self.pub_matrix.publish(msg)

    # --- services and shutdown -------------------------------------------------------
    def _on_save(self, request, response):
        path = self.selector.config.checkpoint_path
        if not path:
            response.success, response.message = False, 'no checkpoint_path configured'
            return response
        try:
            self.selector.save(path)
        except (OSError, ValueError) as exc:
            response.success, response.message = False, f'{path}: {exc}'
            return response
        response.success, response.message = True, f'saved to {path}'
        return response

    def _on_reset(self, request, response):
        self.selector.reset()
        self._publish_matrix()
        response.success, response.message = True, 'matrix, history and timers reset to their initial state'
        return response

    def close(self):
        """On a clean shutdown the latest learning is kept, not only the last periodic checkpoint."""
        if self.selector.config.checkpoint_path and self.selector.decision is not None:
            self.selector.save(self.selector.config.checkpoint_path)


main = main_for(SelectorNode)
