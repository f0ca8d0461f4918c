"""behaviour_node: the bank of behaviour primitives in the ROS graph (docs/behaviours.md).

Per tick (docs/interfaces.md, the tick protocol): one SensorFrame (the
`sensors/frame` bundle, or the 21 standard sensor messages of a stamp with
sensor_input:=topics) and the weights of the selector's `selection` of the same
stamp go through BehaviourBank.step; exactly one `cmd_vel` goes out, stamped t_k
(and one `behaviour/status` while someone subscribes to it). The pairing is the
tick protocol's TickStage: with lockstep:=true the node waits for both halves of a
stamp; otherwise each frame uses the latest selection. A tick seen again (the
simulator re-publishes a tick whose answer it missed) gets the same command
again, without stepping the primitives twice. A `behaviour` message (String)
selects by hand while no selector publishes `selection`.

A TwistStamped on `teleop/cmd_vel` (teleop_keyboard, a human) takes over from the bank for
every tick computed while the newest one is at most teleop_timeout wall seconds old
(override.py): it replaces the primitives' output and goes through the same safety layer; the
selection is still paired and waited for, so the tick protocol is unchanged.
"""
import time

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.node import Node
from std_msgs.msg import String

from emobot_common.contract import (
    FRAME_BASE,
    TOPIC_BEHAVIOUR,
    TOPIC_BEHAVIOUR_STATUS,
    TOPIC_CMD_VEL,
    TOPIC_SELECTION,
    TOPIC_TELEOP_CMD_VEL,
)
from emobot_common.robot_model import ROBOT_PARAM, load_robot
from emobot_common.ros.convert import sec_to_stamp, selection_weights, stamp_to_sec
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import LATCHED, PIPELINE
from emobot_common.ros.sensors import SENSOR_INPUT_PARAM, SensorSubscriber
from emobot_common.ros.spin import StartupError, main_for
from emobot_common.tick_protocol import TickStage
from emobot_interfaces.msg import Selection

from emobot_behaviours.bank import CONTROLLERS, BehaviourBank
from emobot_behaviours.gains import GAINS
from emobot_behaviours.override import Override

PARAMS = [
    ROBOT_PARAM,
    ParamSpec('controller', 'switch_before', 'controller variant of paper §5.2',
              choices=CONTROLLERS, read_only=True),
    ParamSpec('seed', 0, 'seed of the random primitives', min=0, max=2**31 - 1, read_only=True),
    ParamSpec('lockstep', False,
              'compute tick k only with both the sensors and the selection of stamp t_k',
              read_only=True),
    ParamSpec('stamped', True,
              'publish cmd_vel as TwistStamped (stamp = t_k, what lockstep needs); false: plain '
              'Twist, for third-party consumers at real time', read_only=True),
    ParamSpec('sensor_timeout', 0.5,
              'no sensor frame for this long (s, node clock) commands zero velocity',
              min=0.05, max=10.0, read_only=True),
    ParamSpec('teleop_timeout', 0.5,
              'a teleop/cmd_vel command drives instead of the bank until it is this '
              'old (wall s)', min=0.05, max=10.0, read_only=True),
    SENSOR_INPUT_PARAM,
] + list(GAINS)


class BehaviourNode(LeanEntities, Node):
    def __init__(self, **node_options):
        super().__init__('behaviours', **node_options)
        p = declare_parameters(self, PARAMS)
        try:
            self.bank = BehaviourBank(robot=load_robot(p['robot']), seed=p['seed'],
                                      controller=p['controller'],
                                      gains={g.name: p[g.name] for g in GAINS},
                                      sensor_timeout=p['sensor_timeout'])
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        self.override = Override(p['teleop_timeout'])
        self.lockstep, self.stamped = p['lockstep'], p['stamped']
        if self.lockstep and not self.stamped:
            raise StartupError('lockstep needs stamped:=true: the simulator knows the tick '
                               'a cmd_vel answers only by its stamp')
        # A frame older than the newest tick answered is too late to answer (drop_late).
        self.stage = TickStage(('frame', 'selection'), trigger='frame', lockstep=self.lockstep,
                               drop_late=True)
        self.latest_selection = None    # weights of the newest `selection`
        self.manual = None              # weights from a `behaviour` message
        self.silence_reported = False
        self.cmd_pub = self.create_publisher(TwistStamped if self.stamped else Twist,
                                             TOPIC_CMD_VEL, PIPELINE)
        self.status_pub = self.create_publisher(String, TOPIC_BEHAVIOUR_STATUS, PIPELINE)
        self.sensors = SensorSubscriber(self, self.on_frame, source=p['sensor_input'],
                                        num_ir=len(self.bank.robot.ir))
        self.create_subscription(Selection, TOPIC_SELECTION, self.on_selection, PIPELINE)
        self.create_subscription(String, TOPIC_BEHAVIOUR, self.on_behaviour, LATCHED)
        self.create_subscription(TwistStamped, TOPIC_TELEOP_CMD_VEL, self.on_teleop, PIPELINE)
        self.create_timer(0.1, self.on_watchdog)
        self.get_logger().info(f'controller {p["controller"]}, {len(self.bank.ids)} primitives, '
                               f'lockstep {self.lockstep}')

    # --- inputs ------------------------------------------------------------------
    def on_frame(self, frame):
        self.silence_reported = False
        if self.lockstep and self.latest_selection is None and self.manual is not None:
            # Chosen by hand and no selector: the frame is the whole tick.
            self.offer('selection', frame.stamp, self.manual)
        self.offer('frame', frame.stamp, frame)

    def on_selection(self, msg):
        try:
            weights = selection_weights(msg)
        except ValueError as exc:
            self.get_logger().warning(f'{exc}: ignored', throttle_duration_sec=5.0)
            return
        self.latest_selection = weights
        self.offer('selection', stamp_to_sec(msg.header.stamp), weights)

    def on_behaviour(self, msg):
        self.manual = {msg.data: 1.0}
        if self.latest_selection is None:     # the selector's own `behaviour` echoes are not news
            self.get_logger().info(f'behaviour {msg.data!r} selected by hand')

    def on_teleop(self, msg):
        self.override.offer(msg.twist.linear.x, msg.twist.angular.z, time.monotonic())

    # --- one tick -------------------------------------------------------------------
    def offer(self, stream, stamp, value):
        answer = self.stage.offer(stream, stamp, value, self.step)
        if answer is not None:
            self.publish(answer.stamp, answer.value)

    def step(self, stamp, inputs):
        """The command for tick `stamp` (once per stamp: the TickStage answers a repeat)."""
        weights = inputs['selection']
        if weights is None:                   # real time, no selection yet
            weights = self.manual if self.manual is not None else {}
        override, change = self.override.take(time.monotonic())
        if change == 'teleop':
            self.get_logger().info('teleop/cmd_vel takes over from the behaviours')
        elif change == 'bank':
            self.get_logger().info(
                f'no teleop/cmd_vel for {self.override.timeout:g} s: the behaviours drive again')
        cmd = self.bank.step(inputs['frame'], weights, override)
        if cmd.error:
            self.get_logger().warning(cmd.error, throttle_duration_sec=2.0)
        return cmd

    def publish(self, stamp, cmd):
        twist = Twist()
        twist.linear.x, twist.angular.z = float(cmd.v), float(cmd.omega)
        if self.stamped:
            msg = TwistStamped()
            msg.header.stamp = sec_to_stamp(stamp)
            msg.header.frame_id = FRAME_BASE
            msg.twist = twist
            self.cmd_pub.publish(msg)
        else:
            self.cmd_pub.publish(twist)
        if self.status_pub.get_subscription_count():
            self.status_pub.publish(String(data=cmd.status))

    def on_watchdog(self):
        """No frame for sensor_timeout (after a first one): command zero, once per silence."""
        now = self.get_clock().now().nanoseconds * 1e-9
        if self.bank.last_stamp is None or self.silence_reported or not self.bank.silent(now):
            return
        self.silence_reported = True
        cmd = self.bank.stop('sensors silent')
        self.get_logger().warning(
            f'no sensor frame for {now - self.bank.last_stamp:.2f} s: stopping')
        self.publish(now, cmd)


main = main_for(BehaviourNode)
