"""driver_node: the robot's board over a serial line, in place of the simulator.

Publishes the simulator's sensor topics (minus /clock and the sim-only ones) and
the `sensors/frame` bundle, one tick per sensor frame from the board, every
message of a tick stamped with the node clock at the frame's receipt; turns
cmd_vel into track speeds; keeps the link up (docs/driver.md). The protocol,
calibration, kinematics and link logic are pure modules beside this one; this
class only does I/O and wiring.
"""
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist, TwistStamped
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.time import Time
import serial

from emobot_common.contract import TOPIC_CMD_VEL
from emobot_common.drive import CommandGate, track_speeds
from emobot_common.robot_model import load_robot
from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.sensors import SensorPublisher
from emobot_common.ros.spin import StartupError, main_for
from emobot_common.ros.start_gate import StartGate, node_names
from emobot_common.sensor_frame import SensorFrame

from emobot_driver import protocol
from emobot_driver.calibration import load_calibration
from emobot_driver.kinematics import EncoderOdometry, wrap_delta
from emobot_driver.link import DEFAULT_LINK_TIMEOUT, LinkMonitor, LinkState
from emobot_driver.serial_link import SerialLink

PARAMS = (
    ParamSpec('port', '/dev/ttyUSB0', 'serial device of the robot board'),
    ParamSpec('baud', protocol.BAUD, 'serial line speed, bit/s (8N1)', min=1200, max=4000000),
    ParamSpec('cmd_timeout', 0.5, 'no valid cmd_vel for this long (s) -> motors commanded to zero',
              min=0.01, max=10.0),
    ParamSpec('link_timeout', DEFAULT_LINK_TIMEOUT,
              'no valid frame from the board for this long (s) -> link lost (the board '
              f'heartbeats every {protocol.BOARD_HEARTBEAT_PERIOD:g} s even when not streaming)',
              min=0.05, max=10.0),
    ParamSpec('calibration_file', '',
              'sensor/encoder calibration YAML; empty = the package default'),
    ParamSpec('robot_file', '', 'robot description YAML; empty = emobot_common robot.yaml'),
    ParamSpec('reconnect_backoff_min', 0.25, 'first wait (s) before reopening a lost port',
              min=0.01, max=60.0),
    ParamSpec('reconnect_backoff_max', 4.0, 'longest wait (s) between reopen attempts',
              min=0.01, max=600.0),
    ParamSpec('stamped', True, 'subscribe cmd_vel as TwistStamped, as the behaviours node '
              'publishes it; false: plain Twist, for third-party tools'),
    ParamSpec('command_rate', 20.0,
              'motor commands sent per second (also the board watchdog keep-alive)',
              min=5.0, max=200.0),
    ParamSpec('diagnostics_period', 1.0,
              'seconds between /diagnostics reports (also sent on a state change)',
              min=0.1, max=60.0),
    ParamSpec('wait_for_nodes', '', 'comma-separated names of nodes that must read the sensor '
              'topics before the first tick is published (the runner lists the rest of its '
              "graph, recorder included); '' = publish from the first frame", read_only=True),
    ParamSpec('start_delay', 3.0, 'with wait_for_nodes: wall seconds the graph must be still '
              'before the first tick', min=0.0, max=60.0, read_only=True),
)


def _nothing():
    """The reading thread's wake-up when the node polls instead."""


class DriverNode(LeanEntities, Node):
    def __init__(self, data_poll=None, **node_options):
        """data_poll: wall seconds between looks at what the reading thread has received,
        instead of a guard condition it triggers (for an executor without guard conditions,
        such as rclpy's EventsExecutor in emobot_bringup.compose)."""
        super().__init__('driver', **node_options)
        p = declare_parameters(self, PARAMS)
        if self.get_parameter('use_sim_time').value:
            raise StartupError(
                'the driver stamps with the wall clock of the robot: use_sim_time must be false')
        self._port, self._baud = p['port'], p['baud']
        robot = load_robot(p['robot_file'] or None)
        self._cal = load_calibration(p['calibration_file'] or None, robot.ir_min_range,
                                     robot.ir_max_range)
        self._track_width = robot.track_width * self._cal.track_width_factor
        self._limits = (robot.max_track_speed, robot.max_speed, robot.max_turn_rate)

        self._link = LinkMonitor(p['link_timeout'], p['reconnect_backoff_min'],
                                 p['reconnect_backoff_max'])
        self._gate = CommandGate(robot.max_speed, robot.max_turn_rate, p['cmd_timeout'])
        self._odom = EncoderOdometry(self._cal.counts_per_metre, self._track_width)
        self._parser = protocol.StreamParser()
        self._serial = None
        self._motor_seq = 0
        self._last_motor = float('-inf')
        self._last_heartbeat = float('-inf')
        self._command_period = 1.0 / p['command_rate']
        self._last_seq = None
        self._last_stamp_ns = 0
        self._start = time.monotonic()
        self._counts = {'ticks': 0, 'frames_missed': 0, 'board_errors': 0, 'cmd_rejected': 0}
        self._sent = (0, 0)
        self._board_status = 0
        self._reported_state = None
        self._start_gate = StartGate(self, node_names(p['wait_for_nodes']), p['start_delay'])

        self._sensor_pub = SensorPublisher(self, robot)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        if p['stamped']:
            self.create_subscription(TwistStamped, TOPIC_CMD_VEL,
                                     lambda m: self._on_cmd(m.twist), PIPELINE)
        else:
            self.create_subscription(Twist, TOPIC_CMD_VEL, self._on_cmd, PIPELINE)
        # Bytes come from the reading thread of SerialLink through this guard condition (or a
        # poll); the link is kept (reopen, silence, keep-alive commands) from the command timer.
        if data_poll is None:
            self._wake = self.create_guard_condition(self._on_data).trigger
        else:
            self._wake = _nothing
            self.create_timer(data_poll, self._on_data,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_timer(self._command_period, self._keep_link)
        self.create_timer(p['diagnostics_period'], self._publish_diagnostics)
        self.get_logger().info(f'driving the board on {self._port} at {self._baud} bit/s')

    # --- commands ---------------------------------------------------------------
    def _on_cmd(self, twist):
        now = time.monotonic()
        problem = self._gate.offer(twist.linear.x, twist.angular.z, now)
        if problem is not None:
            self._counts['cmd_rejected'] += 1
            self.get_logger().warning(f'cmd_vel refused: {problem}', throttle_duration_sec=2.0)
            return
        self._send_motor(now)

    def _send_motor(self, now):
        left, right = track_speeds(*self._gate.command(now), self._track_width, *self._limits)
        self._sent = (int(round(left * 1000.0)), int(round(right * 1000.0)))
        self._motor_seq = (self._motor_seq + 1) & 0xFFFF
        self._write(
            protocol.encode_motor(protocol.MotorCommand(self._motor_seq, *self._sent)), now)
        self._last_motor = now

    # --- the link -----------------------------------------------------------------
    def _on_data(self):
        if self._serial is None:
            return
        now = time.monotonic()
        pending = self._serial.pending
        while pending and self._serial is not None:
            item = pending.popleft()
            if isinstance(item, Exception):
                self._fail(now, f'read failed: {item}')
                return
            for msg in self._parser.feed(item):
                self._link.received(now)
                self._handle(msg, now)
        if self._link.state != self._reported_state:
            self.get_logger().info(f'link up on {self._port}')
            self._publish_diagnostics()

    def _keep_link(self):
        now = time.monotonic()
        if self._link.due(now):
            self._open(now)
        if self._serial is None:
            return
        if self._link.timed_out(now):
            self._fail(now, f'no valid frame for {self._link.link_timeout} s')
            return
        if now - self._last_motor >= 0.5 * self._command_period:   # not just sent for a cmd_vel
            self._send_motor(now)
        if (self._serial is not None
                and now - self._last_heartbeat >= protocol.HOST_HEARTBEAT_PERIOD):
            uptime_ms = int((now - self._start) * 1000.0)
            self._write(
                protocol.encode_heartbeat(protocol.Heartbeat(uptime_ms, 0, from_board=False)), now)
            self._last_heartbeat = now

    def _open(self, now):
        try:
            self._serial = SerialLink(self._port, self._baud, self._wake)
        except (serial.SerialException, OSError, ValueError) as exc:
            self._fail(now, f'open {self._port}: {exc}')
            return
        self._link.opened(now)
        self._parser.reset()
        self._last_seq = None
        # The motors start stopped: a command from before the outage is stale.
        self._gate.clear()
        self._send_motor(now)
        self.get_logger().debug(f'{self._port} open, waiting for the board')

    def _write(self, frame, now):
        if self._serial is None:
            return
        try:
            self._serial.write(frame)
        except (serial.SerialException, OSError) as exc:
            self._fail(now, f'write failed: {exc}')

    def _fail(self, now, error):
        """Close the port and schedule the next attempt; say so when the state changes."""
        self._close_port()
        self._link.failed(now, error)
        if self._link.state != self._reported_state:
            what = 'link lost' if self._link.state == LinkState.LOST else 'no link'
            self.get_logger().warning(f'{what} ({error}); retrying with back-off')
            self._publish_diagnostics()

    def _close_port(self):
        if self._serial is not None:
            self._serial.close()
            self._serial = None

    # --- messages from the board --------------------------------------------------
    def _handle(self, msg, now):
        if isinstance(msg, protocol.SensorPacket):
            self._publish_tick(msg, now)
        elif isinstance(msg, protocol.ErrorReport):
            self._counts['board_errors'] += 1
            self._link.last_error = f'board: {msg.name} {msg.text}'.strip()
            self.get_logger().warning(self._link.last_error)

    def _publish_tick(self, pkt, received):
        if self._start_gate.wait_for_nodes and not self._start_gate.ready(received):
            return              # no reader matched yet: the tick would reach only some of them
        if self._last_seq is not None:
            gap = wrap_delta(pkt.seq, self._last_seq, 1 << 16) - 1
            if gap > 0:
                self._counts['frames_missed'] += gap
        self._last_seq = pkt.seq
        self._counts['ticks'] += 1
        self._board_status = pkt.status
        # Stamps must differ between ticks (consumers collect a tick by stamp), even
        # when two frames are read in one chunk.
        stamp_ns = max(self.get_clock().now().nanoseconds, self._last_stamp_ns + 1000)
        self._last_stamp_ns = stamp_ns
        stamp = Time(nanoseconds=stamp_ns).to_msg()
        ranges = self._cal.ir_ranges(pkt.ir_raw)
        state = self._odom.update(pkt.enc_left, pkt.enc_right, pkt.time_ms, received)
        frame = SensorFrame(stamp=stamp_ns * 1e-9, ranges=np.asarray(ranges, dtype=float),
                            light_right=self._cal.light_right.lux(pkt.light_right_raw),
                            light_ceiling=self._cal.light_ceiling.lux(pkt.light_ceiling_raw),
                            x=state.x, y=state.y, yaw=state.yaw, v=state.v, omega=state.omega)
        self._sensor_pub.publish(frame, stamp)

    # --- diagnostics ----------------------------------------------------------------
    def _publish_diagnostics(self):
        link, stats = self._link, self._parser.stats
        self._reported_state = link.state
        status = DiagnosticStatus()
        status.name = 'emobot_driver: serial link'
        status.hardware_id = self._port
        status.level = (DiagnosticStatus.OK if link.state == LinkState.CONNECTED
                        else DiagnosticStatus.ERROR)
        status.message = link.state.value
        values = {
            'state': link.state.value, 'port': self._port, 'baud': self._baud,
            'frames_ok': stats.frames_ok, 'frames_dropped': stats.frames_dropped,
            'bad_checksum': stats.bad_checksum, 'bad_header': stats.bad_header,
            'garbage_bytes': stats.garbage_bytes, **self._counts,
            'link_losses': link.losses, 'failed_attempts': link.failed_attempts,
            'reconnects': max(link.connections - 1, 0),
            'board_restarts': self._odom.restarts, 'odom_resyncs': self._odom.resyncs,
            'backoff': f'{link.backoff:.3f}', 'cmd_timeouts': self._gate.timeouts,
            'motor_left_mm_s': self._sent[0], 'motor_right_mm_s': self._sent[1],
            'board_status': f'0x{self._board_status:02x}', 'last_error': link.last_error,
        }
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [status]
        self._diag_pub.publish(msg)

    def close(self):
        """Stop the motors on the way out (best effort: ROS is already shut down)
        and release the port."""
        if self._serial is not None:
            stop = protocol.MotorCommand((self._motor_seq + 1) & 0xFFFF, 0, 0)
            try:
                self._serial.write(protocol.encode_motor(stop))
            except (serial.SerialException, OSError):
                pass
            self._close_port()


main = main_for(DriverNode)
