"""selector_node: the action selection of the EMOBOT graph (tick protocol step 4).

Thin ROS layer over emobot_selector.selector.Selector: it declares the parameters,
pairs each `ivs/state` with the learning inputs of the same stamp (TickStage, the
tick protocol), calls Selector.step and publishes the decision and the introspection topics.
Setting `matrix_file` while it runs loads that file (Selector.reload, with `reload_mode`); a file
that does not parse or does not fit is refused with the reason, and the matrix stays.
docs/selector.md lists every topic and parameter.
"""
from array import array
import json
import time

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import Float32, Float32MultiArray, MultiArrayDimension, String
from std_srvs.srv import Trigger

from emobot_common import contract
from emobot_common.contract import (
    ALL_INTERNAL_VALUES,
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
from emobot_common.schema import from_params, param_specs
from emobot_common.tick_protocol import TickStage
from emobot_interfaces.msg import Contacts, InternalValues, Selection, VirtualSensors

from emobot_selector.reinforcement import reinforcement_input_from
from emobot_selector.selector import RELOAD_MODES, Selector, SelectorConfig

LEARNING_INPUTS = ('virtual', 'contacts', 'frame')

PARAMS = [
    ParamSpec('seed', 0, 'seed of the selection and initialisation random generators', min=0,
              max=contract.SEED_MAX, read_only=True),
    ParamSpec('lockstep', False,
              'wait for every learning input of a stamp before deciding (tick protocol)',
              read_only=True),
    ParamSpec('learning_inputs', list(LEARNING_INPUTS),
              'stamped inputs paired with ivs/state: virtual (virtual/state), contacts, frame '
              '(IR + odom; left out while weight_objective is 0, since only the objective '
              'function reads it)', read_only=True),
    *param_specs(SelectorConfig),
    SENSOR_INPUT_PARAM,
    ParamSpec('matrix_period', 1.0, 's of stamp time between selector/matrix snapshots', min=1e-3,
              read_only=True),
    ParamSpec('reload_mode', 'replace',
              'what setting matrix_file at run time does with the learnt priorities: '
              'replace them all, or keep the boxes learning changed', choices=RELOAD_MODES,
              read_only=False),
]
"""The node's own parameters, then the core's (SelectorConfig's schema)."""


class SelectorNode(LeanEntities, Node):
    def __init__(self, **node_options):
        super().__init__('selector', **node_options)
        p = declare_parameters(self, PARAMS)
        inputs = tuple(p['learning_inputs'] or ())      # `name:=[]` arrives as None
        for name in inputs:
            if name not in LEARNING_INPUTS:
                raise StartupError(
                    f'learning_inputs: {name!r} is not one of {list(LEARNING_INPUTS)}')
        if p['weight_objective'] == 0.0 and p['neural_rangers'] == 0:
            # The sensor frame feeds only the objective function and a network with ranger inputs:
            # without them its subscription would cost a callback per tick for nothing.
            inputs = tuple(name for name in inputs if name != 'frame')
        try:
            self.selector = Selector(from_params(SelectorConfig, p), p['seed'])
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
            self.create_subscription(VirtualSensors, TOPIC_VIRTUAL_STATE, self._on_virtual,
                                     PIPELINE)
        if 'contacts' in inputs:
            self.create_subscription(Contacts, TOPIC_CONTACTS, self._on_contacts, SENSOR_SUB)
        if 'frame' in inputs:
            self.sensors = SensorSubscriber(self,
                                            lambda frame: self._add('frame', frame.stamp, frame),
                                            source=p['sensor_input'])
        self._reward_log = LogBudget()      # every bad reward is shown, up to 5 per 5 s
        self.create_subscription(Float32, TOPIC_REWARD, self._on_reward, PIPELINE)
        self.create_service(Trigger, '~/save', self._on_save)
        self.create_service(Trigger, '~/reset', self._on_reset)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self.pub_info.publish(String(data=json.dumps({
            'axes': list(self.layout.axes), 'levels': list(LEVELS),
            'behaviours': list(self.layout.behaviours), 'policy': p['policy'],
            'partition': p['partition']})))
        self._publish_matrix()
        source = self.selector.restored_from
        self.get_logger().info(
            f'{p["policy"]} selector over {list(self.layout.axes)} '
            f'({self.layout.n_boxes} boxes, {len(self.layout.behaviours)} behaviours), rule '
            f'{p["rule"]}' +
            (f', continuing from {source} (stamp {self.selector.resume_stamp})' if source else ''))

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
            # a repeated stamp: the same answer, no learning
            self._publish_selection(answer.value, answer.stamp)

    def _on_reward(self, msg):
        last = self.selector.decision
        used = self.selector.reward(last.stamp if last else 0.0, msg.data)
        if used is not None and used == msg.data:
            return
        held = self._reward_log.take(time.monotonic())
        if held is None:
            return
        text = (f'dropped a non-finite reward ({msg.data})'
                if used is None else f'reward {msg.data} clipped to {used}')
        self.get_logger().warning(text + LogBudget.suffix(held))

    # --- the tick --------------------------------------------------------------------
    def _tick(self, stamp, inputs):
        """Tick `stamp` (called once per stamp by the TickStage): decide, publish,
        return the Decision."""
        last = self.selector.decision
        values = {name: value for name, value in inputs['ivs'].items()
                  if name in ALL_INTERNAL_VALUES}
        restarts = self.selector.clock_restarts
        try:
            self.selector.step(
                stamp, values,
                reinforcement_input_from(inputs.get('virtual'), inputs.get('contacts'),
                                         inputs.get('frame')))
            if self.selector.clock_restarts != restarts:
                self.get_logger().warning(
                    f'time went back from {last.stamp:.3f} to {stamp:.3f} s: keeping the '
                    'matrix, starting history, dwell and timers again')
                self._matrix_at = None
        except ValueError as exc:
            self.get_logger().warning(
                f'ivs/state at {stamp:.3f}: {exc}; keeping the last decision',
                throttle_duration_sec=5.0)
            if last is not None:
                self._publish_selection(last, stamp)
            return None
        decision = self.selector.decision
        self._publish_selection(decision, stamp)
        if decision.behaviour != self._latched:  # also the first after a restart from a checkpoint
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
        """`selection` for tick `stamp`: the weights (Selector.weights: one-hot, or the shares for
        the mix), the chosen id, the box and its priorities."""
        levels = [self._level_index[level] for level in self.layout.box_levels(decision.box)]
        self.pub_selection.publish(
            selection_msg(stamp, self.layout.behaviours, self.selector.weights(decision),
                          decision.behaviour, self.layout.axes, levels, decision.priorities))

    def _publish_matrix(self):
        """The whole matrix, to those who listen (a plot, the recorder); nobody else reads it."""
        if not self.pub_matrix.get_subscription_count():
            return
        matrix = self.selector.matrix()
        msg = Float32MultiArray()
        boxes, behaviours = matrix.shape
        msg.layout.dim = [
            MultiArrayDimension(label='box', size=boxes, stride=boxes * behaviours),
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
        response.success, response.message = (
            True, 'matrix, history and timers reset to their initial state')
        return response

    def _on_set_parameters(self, params):
        """matrix_file set at run time: load it now (with reload_mode, from the same call or as it
        is); a file that does not parse or does not match the matrix is refused and nothing
        changes."""
        by_name = {param.name: param.value for param in params}
        mode = by_name.get('reload_mode', self.get_parameter('reload_mode').value)
        if mode not in RELOAD_MODES:
            return SetParametersResult(successful=False,
                                       reason=f'reload_mode must be one of {list(RELOAD_MODES)}')
        if 'matrix_file' not in by_name:
            return SetParametersResult(successful=True)
        try:
            done = self.selector.reload(by_name['matrix_file'], mode)
        except ValueError as exc:
            self.get_logger().warning(f'matrix_file refused: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        self.get_logger().info(f'matrix_file loaded ({mode}): {done}')
        self._publish_matrix()
        return SetParametersResult(successful=True, reason=done)

    def close(self):
        """On a clean shutdown the latest learning is kept, not only the last periodic
        checkpoint."""
        if self.selector.config.checkpoint_path and self.selector.decision is not None:
            self.selector.save(self.selector.config.checkpoint_path)


main = main_for(SelectorNode)
