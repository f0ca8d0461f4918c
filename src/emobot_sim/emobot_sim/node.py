"""sim_node: the headless simulator on ROS 2 (docs/sim.md).

The node declares its parameters, loads the world, and steps the one core
(emobot_sim.simulator.Simulator) either on a wall-clock timer (real time, or a
factor of it) or in lockstep with the controller: publish tick k, wait for the
cmd_vel stamped t_k that answers it, step, publish tick k+1, and with
max_recorder_lag never more than that many ticks ahead of the last tick the
recorder reports written (docs/interfaces.md, the tick protocol; its rules are
emobot_common.tick_protocol.LockstepSource). It is the source of /clock, so its
own timers run on the steady wall clock, never on simulated time.
"""
import math
import time

from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from visualization_msgs.msg import MarkerArray

from emobot_common import contract
from emobot_common.drive import CommandGate
from emobot_common.ros.convert import contacts_msg, odometry_msg, sec_to_stamp, stamp_to_sec
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import declare_parameters
from emobot_common.ros.qos import LATCHED_PUB, PIPELINE, SENSOR_PUB
from emobot_common.ros.sensors import SensorPublisher
from emobot_common.ros.spin import StartupError, main_for
from emobot_common.ros.start_gate import StartGate, node_names
from emobot_common.tick_protocol import REPEAT, STEP, LockstepSource
from emobot_interfaces.msg import Contacts, InternalValues, Selection, VirtualSensors

from emobot_sim.markers import scene
from emobot_sim.parameters import PARAMS
from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world

STAGE_TOPICS = ((contract.TOPIC_VIRTUAL_STATE, VirtualSensors),
                (contract.TOPIC_IVS_STATE, InternalValues),
                (contract.TOPIC_SELECTION, Selection))
"""The outputs of the stages between a tick and its cmd_vel, in pipeline order, and their types."""


class SimNode(LeanEntities, Node):
    def __init__(self, **node_options):
        super().__init__('sim', **node_options)
        p = declare_parameters(self, PARAMS)
        try:
            world = load_world(p['world'])
            self.sim = Simulator(world, robot=p['robot'], seed=p['seed'],
                                 physics_rate=p['physics_rate'], sensor_rate=p['sensor_rate'])
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        robot = self.sim.robot
        self.gate = CommandGate(robot.max_speed, robot.max_turn_rate, p['cmd_timeout'])
        self.lockstep, self.stamped = p['lockstep'], p['stamped']
        if self.lockstep and not self.stamped:
            raise StartupError(
                'lockstep needs stamped:=true: only the stamp of a cmd_vel tells which tick it '
                'answers (plain Twist is for third-party tools at real time)')
        self.wait_for_nodes = node_names(p['wait_for_nodes'])
        self.start_gate = StartGate(self, self.wait_for_nodes, p['start_delay'],
                                    'lockstep' if p['lockstep'] else 'start')
        self.end_time = p['end_time']
        self.marker_every = (max(1, round(p['sensor_rate'] / p['marker_rate']))
                             if p['marker_rate'] > 0 else 0)
        self.ticks = 0
        self.finished = False
        # What ends the run once end_time is reached: this process's context, which ends its spin;
        # in a composed graph (emobot_bringup.compose) the composition's orderly stop instead.
        self.end_run = self.context.try_shutdown
        max_recorder_lag = p['max_recorder_lag'] if self.lockstep else 0
        # The tick protocol's source side (lockstep): await each answer, repeat a tick, pace.
        self.ticker = LockstepSource(self.sim.sensor_rate, p['lockstep_timeout'], max_recorder_lag,
                                     p['recorder_timeout']) if self.lockstep else None

        self.clock_pub = self.create_publisher(ClockMsg, contract.TOPIC_CLOCK, SENSOR_PUB)
        self.sensor_pub = SensorPublisher(self, robot)
        self.truth_pub = self.create_publisher(Odometry, contract.TOPIC_GROUND_TRUTH, SENSOR_PUB)
        self.contacts_pub = self.create_publisher(Contacts, contract.TOPIC_CONTACTS, SENSOR_PUB)
        self.marker_pub = self.create_publisher(MarkerArray, contract.TOPIC_MARKERS, LATCHED_PUB)
        self.create_subscription(TwistStamped if self.stamped else Twist, contract.TOPIC_CMD_VEL,
                                 self.on_cmd_vel, PIPELINE)
        if max_recorder_lag:
            self.create_subscription(ClockMsg, contract.TOPIC_RECORDER_PROGRESS,
                                     self.on_recorder_progress, PIPELINE)
        self._declare_wall_parameters(world)

        steady = Clock(clock_type=ClockType.STEADY_TIME)
        # lockstep stall diagnosis: the last stamp seen on each stage's output
        self.stage_stamps = None
        self.real_time_period = self.sim.period / p['speed']
        if self.lockstep:
            self.create_timer(min(0.02, p['lockstep_timeout'] / 4), self.on_lockstep_watchdog,
                              clock=steady)
        elif self.wait_for_nodes:
            # The runner's graph: the first tick waits for it as in lockstep, so that the recorder
            # and the controller have the run from its first tick; then the clock runs.
            self.start_timer = self.create_timer(0.02, self.on_real_time_start, clock=steady)
        else:
            self.start_real_time()
        mode = 'lockstep' if self.lockstep else f'speed x{p["speed"]:g}'
        if max_recorder_lag:
            mode += f' at most {max_recorder_lag} ticks ahead of the recorder'
        self.get_logger().info(f'world {world.name!r} ({world.source}), {mode}, seed {p["seed"]}, '
                               f'physics {p["physics_rate"]:g} Hz, sensors {p["sensor_rate"]:g} Hz'
                               + (f', until t={self.end_time:g} s' if self.end_time > 0 else ''))

    # --- the tick ----------------------------------------------------------------
    def advance(self):
        """Apply the current command for one control period and publish the new tick."""
        v, omega = self.gate.command(self.sim.time)
        self.sim.step(v, omega)
        self.publish_tick()

    def publish_tick(self):
        """/clock, the robot's sensors (SensorPublisher: the bundle, then each standard topic
        that has a reader), then ground truth and contacts if someone reads them."""
        frame = self.sim.observe()
        self.ticks += 1
        stamp = sec_to_stamp(frame.stamp)
        self.clock_pub.publish(ClockMsg(clock=stamp))
        self.sensor_pub.publish(frame, stamp)
        if self.truth_pub.get_subscription_count():
            (x, y, yaw), (v, vy, omega) = self.sim.pose, self.sim.twist
            self.truth_pub.publish(
                odometry_msg(stamp, contract.FRAME_WORLD, x, y, yaw, v, omega, vy=vy))
        if self.contacts_pub.get_subscription_count():
            self.contacts_pub.publish(contacts_msg(stamp, self.sim.contacts, self.sim.in_contact))
        tick = round(frame.stamp * self.sim.sensor_rate)
        if self.ticks == 1 or (self.marker_every and tick % self.marker_every == 0
                               and self.marker_pub.get_subscription_count()):
            self.publish_markers(stamp, frame)
        if self.ticker is not None:
            self.ticker.published(frame.stamp, time.monotonic())
        if self.end_time > 0 and frame.stamp >= self.end_time - 1e-9 and not self.finished:
            self.finish()

    def publish_markers(self, stamp=None, frame=None):
        frame = frame or self.sim.observe()
        stamp = stamp or sec_to_stamp(frame.stamp)
        self.marker_pub.publish(scene(stamp, self.sim.walls(), self.sim.world, self.sim.robot,
                                      self.sim.pose, frame.ranges))

    def finish(self):
        self.finished = True
        if self.ticker is not None:
            self.ticker.stop()
        self.get_logger().info(
            f'end_time {self.end_time:g} s reached after {self.ticks} ticks: shutting down')
        # Leave a moment for the reliable publishers to deliver the last tick (and the rest of the
        # graph to answer it), then end the run.
        self._end_timer = self.create_timer(0.2, self._on_end_timer,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _on_end_timer(self):
        self._end_timer.cancel()
        self.end_run()

    # --- real time ---------------------------------------------------------------
    def start_real_time(self):
        self.publish_tick()
        self.create_timer(self.real_time_period, self.on_timer,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def on_real_time_start(self):
        if self.start_gate.ready(time.monotonic()):
            self.destroy_timer(self.start_timer)
            self.start_real_time()

    def on_timer(self):
        if not self.finished:
            self.advance()

    # --- lockstep ----------------------------------------------------------------
    def on_lockstep_watchdog(self):
        if self.finished:
            return
        now = time.monotonic()
        if self.ticks == 0:
            if self.start_gate.ready(now):
                self.publish_tick()
            return
        action = self.ticker.poll(now)
        if action == STEP:
            self.get_logger().warning(
                f'lockstep: no word on {contract.TOPIC_RECORDER_PROGRESS} for '
                f'{self.ticker.recorder_timeout:g} s (recorder at '
                f't={self.ticker.recorded_tick * self.sim.period:.2f} s, simulator at '
                f't={self.sim.time:.2f} s): going on without pacing; the bag may miss ticks')
            self.advance()
        elif action == REPEAT:
            text = (f'lockstep: no cmd_vel for t={self.sim.time:.3f} s within '
                    f'{self.ticker.answer_timeout:g} s: publishing the tick again')
            if self.ticks == 1:     # the first tick: the rest of the graph is still starting up
                self.get_logger().info(text + ' (the graph is starting)',
                                       throttle_duration_sec=5.0)
            else:
                self.get_logger().warning(f'{text}; {self.stall_diagnosis()}',
                                          throttle_duration_sec=5.0)
            self.ticks -= 1
            self.publish_tick()

    def stall_diagnosis(self) -> str:
        """Which node of the pipeline has not answered the tick
        (docs/interfaces.md, the tick protocol).

        Nodes of wait_for_nodes gone from the graph are named at once. The stages' outputs are
        read only from the first stall on (a reader costs every tick), so the first warning of a
        stall may not know the stage yet.
        """
        gone = sorted(self.wait_for_nodes - set(self.get_node_names()))
        parts = [f'gone from the graph: {", ".join(gone)}'] if gone else []
        if self.stage_stamps is None:
            self.stage_stamps = {}
            for topic, msg_type in STAGE_TOPICS:
                self.create_subscription(msg_type, topic, self.stage_reader(topic), PIPELINE)
            parts.append('now watching the pipeline to name the node that stops answering')
            return '; '.join(parts)
        now = self.sim.time
        for topic in [topic for topic, _ in STAGE_TOPICS] + [contract.TOPIC_CMD_VEL]:
            stamp = self.stage_stamps.get(topic)
            if topic == contract.TOPIC_CMD_VEL or stamp is None or stamp < now - 0.5e-3:
                nodes = sorted({info.node_name for info in self.get_publishers_info_by_topic(
                    self.resolve_topic_name(topic))}) or ['no publisher']
                seen = 'nothing yet' if stamp is None else f't={stamp:.3f} s'
                if topic != contract.TOPIC_CMD_VEL:
                    parts.append(f'{", ".join(nodes)} has not answered ({topic}: {seen})')
                else:
                    parts.append(
                        f'{", ".join(nodes)} has not answered (every stage before it has)')
                break
        return '; '.join(parts)

    def stage_reader(self, topic):
        def on_stage(msg):
            self.stage_stamps[topic] = stamp_to_sec(msg.header.stamp)
        return on_stage

    def on_recorder_progress(self, msg):
        if self.ticker.progress(stamp_to_sec(msg.clock), time.monotonic()) and not self.finished:
            self.advance()

    # --- inputs ------------------------------------------------------------------
    def on_cmd_vel(self, msg):
        twist = msg.twist if self.stamped else msg
        if self.ticker is not None and not self.ticker.answer(stamp_to_sec(msg.header.stamp)):
            return  # not the answer to the awaited tick (e.g. to a repeated one)
        problem = self.gate.offer(twist.linear.x, twist.angular.z, self.sim.time)
        if problem:
            self.get_logger().warning(
                f'cmd_vel ignored, holding the last valid command: {problem}',
                throttle_duration_sec=2.0)
        if self.ticker is not None and self.ticker.release(time.monotonic()):
            self.advance()

    # --- moving walls during a run ---------------------------------------------------
    def _declare_wall_parameters(self, world):
        """walls.<id>.offset [dx m, dy m, dyaw deg] and walls.<id>.present for each
        movable wall."""
        self.wall_state = {}
        for wall in world.walls:
            if not wall.movable:
                continue
            offset = self.declare_parameter(f'walls.{wall.id}.offset', [0.0, 0.0, 0.0]).value
            present = self.declare_parameter(f'walls.{wall.id}.present', True).value
            self.wall_state[wall.id] = [list(offset), present]
            problem = self._apply_wall(wall.id, list(offset), present)
            if problem:
                raise StartupError(f'parameter walls.{wall.id}: {problem}')
        self.add_on_set_parameters_callback(self.on_set_parameters)

    def _apply_wall(self, wall_id, offset, present):
        if len(offset) != 3 or not all(isinstance(v, float) and math.isfinite(v) for v in offset):
            return (f'offset must be three finite numbers [dx m, dy m, dyaw deg], '
                    f'got {list(offset)}')
        if present:
            self.sim.move_wall(wall_id, offset[0], offset[1], math.radians(offset[2]))
        else:
            self.sim.remove_wall(wall_id)
        return None

    def on_set_parameters(self, params):
        for param in params:
            name = param.name
            if not name.startswith('walls.'):
                continue
            wall_id, _, field = name[len('walls.'):].rpartition('.')
            state = self.wall_state.get(wall_id)
            if state is None:
                return SetParametersResult(successful=False,
                                           reason=f'{name}: no movable wall {wall_id!r}')
            offset, present = state
            if field == 'offset':
                offset = [float(v) if isinstance(v, (int, float)) else v for v in param.value]
            elif field == 'present':
                present = bool(param.value)
            problem = self._apply_wall(wall_id, offset, present)
            if problem:
                return SetParametersResult(successful=False, reason=f'{name}: {problem}')
            state[:] = [offset, present]
            self.get_logger().info(f'wall {wall_id!r} '
                                   + (f'moved by {offset}' if present else 'removed'))
            self.publish_markers()
        return SetParametersResult(successful=True)


main = main_for(SimNode)
