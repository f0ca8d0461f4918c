"""An emulated EMOBOT board behind a pseudo-terminal, for the driver tests.

The driver opens `path`, a symlink to the slave side of a pty; the emulator
holds the master side in a thread of the test process. It speaks
docs/driver-protocol.md through emobot_driver.protocol, moves a kinematic
skid-steer robot in a rectangular room with encoder noise, and answers at
`rate` Hz with sensor frames. Faults on request:
- unplug(): the pty goes away and the path vanishes (as /dev/ttyUSB0 does);
  replug(): a new pty behind the same path (the symlink is repointed);
- stall(True): the board falls silent, heartbeats too (it keeps listening and moving);
- reset(): the board restarts, its clock and counters from zero;
- inject_*(): garbage bytes, frames with a bad CRC, truncated frames, a wrong
  length, written between two regular frames.
The board firmware's own watchdog is emulated too: no MOTOR frame for
BOARD_WATCHDOG seconds stops the motors.
"""
import errno
import math
import os
import pty
import select
import threading
import time
import tty

import numpy as np

from emobot_common.robot_model import load_robot

from emobot_driver import protocol
from emobot_driver.calibration import load_calibration

BOARD_WATCHDOG = 0.25
STEP = 0.005
FAR_VOLTS = 0.30        # what a GP2Y0A21 puts out with nothing in range
NEAR_VOLTS = 2.80       # an object at 6-10 cm: above the 10 cm point of the curve


class BoardEmulator:
    def __init__(self, path, rate=20.0, seed=0, encoder_noise=0.01, room=(3.0, 4.0),
                 start=(1.5, 2.0, 0.3)):
        self.path = str(path)
        self.rate = rate
        self.room = room
        self.encoder_noise = encoder_noise
        self.robot = load_robot()
        self.cal = load_calibration()
        self._rng = np.random.default_rng(seed)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None
        self._master = self._slave = None
        self._parser = protocol.StreamParser(
            accept_types=(protocol.MOTOR, protocol.HOST_HEARTBEAT))
        self._pending = []                   # injected byte strings, written before the next frame
        self._stalled = False
        self._reset_pending = False
        # The robot: true pose in the room and the encoder counters.
        self.start_pose = start
        self.x, self.y, self.yaw = start
        self._tracks = (0.0, 0.0)            # m/s now driving
        self._enc = [0.0, 0.0]               # noisy cumulative distance (m) per track
        self._seq = 0
        self._t0 = time.monotonic()
        self._last_motor_rx = float('-inf')
        self._watchdog_tripped = False
        # What the tests look at.
        self.motor_log = []                  # (monotonic time, connection, left mm/s, right mm/s)
        self.connection = 0                  # increments with every replug
        self.frames_sent = 0
        self.watchdog_stops = 0
        self.heartbeats_rx = 0
        self.dropped_writes = 0
        self.travelled = 0.0                 # path length (m) and total turning (rad), true
        self.turned = 0.0

    # --- life cycle -------------------------------------------------------------
    def __enter__(self):
        self._plug()
        self._thread = threading.Thread(target=self._run, name='board-emulator', daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.unplug()
        return False

    def _plug(self):
        master, slave = pty.openpty()
        tty.setraw(slave)  # no echo, no line editing before the driver configures it
        os.set_blocking(master, False)
        tmp = self.path + '.new'
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(os.ttyname(slave), tmp)
        os.replace(tmp, self.path)           # repoint atomically: the path never names a dead pty
        with self._lock:
            self._master, self._slave = master, slave

    def unplug(self):
        with self._lock:
            master, slave = self._master, self._slave
            self._master = self._slave = None
        if os.path.lexists(self.path):
            os.unlink(self.path)
        for fd in (master, slave):
            if fd is not None:
                os.close(fd)

    def replug(self):
        with self._lock:
            self.connection += 1
        self._plug()

    def reset(self):
        """The board restarts (a brown-out) right after its next frame: clock, seq and
        encoders from zero, motors off. Right after a frame, so that no motion falls between
        the last frame of the old session and the restart."""
        with self._lock:
            self._reset_pending = True

    def _restart(self):
        self._t0 = time.monotonic()
        self._seq = 0
        self._enc = [0.0, 0.0]
        self._tracks = (0.0, 0.0)
        self._last_motor_rx = float('-inf')
        self._reset_pending = False

    def stall(self, on: bool):
        with self._lock:
            self._stalled = on

    # --- fault injection ----------------------------------------------------------
    def _inject(self, data: bytes):
        with self._lock:
            self._pending.append(data)

    def inject_garbage(self, data: bytes):
        self._inject(data)

    def inject_bad_checksum(self, packet: protocol.SensorPacket):
        frame = bytearray(protocol.encode_sensor(packet))
        frame[-1] ^= 0x5A
        self._inject(bytes(frame))

    def inject_short(self, packet: protocol.SensorPacket, keep: int):
        """The first `keep` bytes of a frame, as when a cable is jostled."""
        self._inject(protocol.encode_sensor(packet)[:keep])

    def inject_wrong_length(self):
        self._inject(protocol.SYNC + bytes((protocol.SENSOR, 20)) + bytes(22))

    def marker_packet(self, raw: int) -> protocol.SensorPacket:
        """A sensor packet with every infrared value `raw`, at the board's current seq."""
        with self._lock:
            return protocol.SensorPacket(seq=self._seq, time_ms=self._time_ms(),
                                         ir_raw=(raw,) * len(self.robot.ir), light_right_raw=0,
                                         light_ceiling_raw=0, enc_left=0, enc_right=0, status=0)

    # --- observation --------------------------------------------------------------
    def pose_from_start(self):
        """The true pose in the frame of the start pose (where the driver's odom begins)."""
        with self._lock:
            x0, y0, yaw0 = self.start_pose
            dx, dy = self.x - x0, self.y - y0
            c, s = math.cos(yaw0), math.sin(yaw0)
            dyaw = math.atan2(math.sin(self.yaw - yaw0), math.cos(self.yaw - yaw0))
            return c * dx + s * dy, -s * dx + c * dy, dyaw

    def driving(self):
        with self._lock:
            return self._tracks

    def motors_since(self, index):
        with self._lock:
            return list(self.motor_log[index:])

    # --- the board ----------------------------------------------------------------
    def _time_ms(self):
        return int((time.monotonic() - self._t0) * 1000.0)

    def _run(self):
        next_frame = next_beat = time.monotonic()
        last = time.monotonic()
        while not self._stop.is_set():
            with self._lock:
                master = self._master
            if master is not None:
                try:
                    ready, _, _ = select.select([master], [], [], STEP)
                except (OSError, ValueError):   # closed by unplug() meanwhile
                    ready = []
                if ready:
                    self._receive(master)
            else:
                time.sleep(STEP)
            now = time.monotonic()
            self._move(now, now - last)
            last = now
            if now >= next_frame:
                next_frame += 1.0 / self.rate
                self._send_frame()
            if now >= next_beat:
                next_beat += 0.5
                with self._lock:
                    stalled = self._stalled
                if not stalled:
                    self._send(protocol.encode_heartbeat(
                        protocol.Heartbeat(self._time_ms(), 1, from_board=True)))

    def _receive(self, master):
        try:
            data = os.read(master, 4096)
        except OSError as exc:
            if exc.errno in (errno.EAGAIN, errno.EIO, errno.EBADF):
                return
            raise
        for msg in self._parser.feed(data):
            with self._lock:
                if isinstance(msg, protocol.MotorCommand):
                    self._last_motor_rx = time.monotonic()
                    self._watchdog_tripped = False
                    self.motor_log.append(
                        (self._last_motor_rx, self.connection, msg.left_mm_s, msg.right_mm_s))
                    limit = self.robot.max_track_speed
                    self._tracks = (max(-limit, min(limit, msg.left_mm_s / 1000.0)),
                                    max(-limit, min(limit, msg.right_mm_s / 1000.0)))
                else:
                    self.heartbeats_rx += 1

    def _move(self, now, dt):
        with self._lock:
            if now - self._last_motor_rx > BOARD_WATCHDOG and not self._watchdog_tripped:
                self._watchdog_tripped = True
                if self._tracks != (0.0, 0.0):
                    self.watchdog_stops += 1
                    self._pending.append(
                        protocol.encode_error(protocol.ErrorReport(3, 'no MOTOR for 250 ms')))
                self._tracks = (0.0, 0.0)
            left, right = self._tracks
            width = self.robot.track_width * self.cal.track_width_factor
            ds, dyaw = (left + right) / 2.0 * dt, (right - left) / width * dt
            if abs(dyaw) > 1e-12:        # exact arc
                radius = ds / dyaw
                self.x += radius * (math.sin(self.yaw + dyaw) - math.sin(self.yaw))
                self.y -= radius * (math.cos(self.yaw + dyaw) - math.cos(self.yaw))
            else:
                self.x += ds * math.cos(self.yaw)
                self.y += ds * math.sin(self.yaw)
            self.yaw += dyaw
            self.travelled += abs(ds)
            self.turned += abs(dyaw)
            noise = (self._rng.normal(0.0, self.encoder_noise, 2) if self.encoder_noise
                     else (0.0, 0.0))
            self._enc[0] += left * dt * (1.0 + noise[0])
            self._enc[1] += right * dt * (1.0 + noise[1])

    def _ir_raw(self):
        raws = []
        for pose in self.robot.ir:
            c, s = math.cos(self.yaw), math.sin(self.yaw)
            sx, sy = self.x + c * pose.x - s * pose.y, self.y + s * pose.x + c * pose.y
            d = _distance_to_walls(sx, sy, self.yaw + pose.heading, self.room)
            if d > self.cal.distances[-1]:
                volts = FAR_VOLTS
            elif d < self.cal.distances[0]:
                volts = NEAR_VOLTS
            else:
                volts = float(
                    np.interp(1.0 / d, 1.0 / self.cal.distances[::-1], self.cal.volts[::-1]))
            raws.append(int(round(volts / self.cal.adc_vref * self.cal.adc_max)))
        return tuple(raws)

    def _send_frame(self):
        with self._lock:
            if self._stalled:
                return
            pending, self._pending = self._pending, []
            cpm = self.cal.counts_per_metre
            self._seq = (self._seq + 1) & 0xFFFF
            packet = protocol.SensorPacket(seq=self._seq, time_ms=self._time_ms(),
                                           ir_raw=self._ir_raw(), light_right_raw=120,
                                           light_ceiling_raw=40 if self.x > 1.0 else 400,
                                           enc_left=int(math.floor(self._enc[0] * cpm)),
                                           enc_right=int(math.floor(self._enc[1] * cpm)), status=0)
        for data in pending:
            self._send(data)
        self._send(protocol.encode_sensor(packet))
        with self._lock:
            self.frames_sent += 1
            if self._reset_pending:
                self._restart()

    def _send(self, data):
        with self._lock:
            master = self._master
        if master is None:
            return
        try:
            os.write(master, data)
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EIO, errno.EBADF):
                raise
            self.dropped_writes += 1


def _distance_to_walls(x, y, heading, room):
    """Distance along a ray from (x, y) inside the rectangle [0, w] x [0, h] to its boundary."""
    w, h = room
    dx, dy = math.cos(heading), math.sin(heading)
    best = math.inf
    if dx > 1e-12:
        best = min(best, (w - x) / dx)
    elif dx < -1e-12:
        best = min(best, -x / dx)
    if dy > 1e-12:
        best = min(best, (h - y) / dy)
    elif dy < -1e-12:
        best = min(best, -y / dy)
    return best


def main(argv=None):
    """Run the emulated board until SIGINT/SIGTERM (for trying the driver by hand).

    PYTHONPATH=src/emobot_common:src/emobot_driver \\
        .venv/bin/python tests/driver/board_emulator.py /tmp/ttyEMOBOT
    then: scripts/emobot run --driver hardware --port /tmp/ttyEMOBOT --duration 20 --no-record
    """
    import argparse
    import signal

    parser = argparse.ArgumentParser(description=main.__doc__.split('\n')[0])
    parser.add_argument('path', help='the symlink the driver opens')
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args(argv)
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    with BoardEmulator(args.path, seed=args.seed) as board:
        print(f'board emulator on {args.path}', flush=True)
        stop.wait()
        x, y, yaw = board.pose_from_start()
        moving = sum(1 for entry in board.motor_log if entry[2:] != (0, 0))
        print(f'moved to x={x:.3f} y={y:.3f} yaw={yaw:.3f} from the start; '
              f'{len(board.motor_log)} motor commands, {moving} non-zero', flush=True)


if __name__ == '__main__':
    main()
