"""The serial line protocol between the driver node and the robot's board.

docs/driver-protocol.md is the specification firmware is written against; this
module is its reference implementation (the test board emulator uses it too).

Frame:  0xAA 0x55 | type u8 | len u8 | payload (len bytes) | crc u16
All multi-byte fields are little-endian. The CRC is CRC-16/CCITT-FALSE
(poly 0x1021, init 0xFFFF, no reflection, no final xor) over type, len and
payload. There is no byte stuffing: the sync pair may occur inside a payload,
and the parser relies on the length check and the CRC to reject a false start.
"""
import binascii
from dataclasses import dataclass
import struct

from emobot_common.contract import NUM_IR

SYNC = b'\xaa\x55'
BAUD = 115200
HOST_HEARTBEAT_PERIOD = 1.0     # s (docs/driver-protocol.md)
BOARD_HEARTBEAT_PERIOD = 0.5    # s; the board sends it even when it is not streaming sensors
HEADER_SIZE = 4          # sync (2) + type + len
CRC_SIZE = 2

# Message types. Host -> board below 0x80, board -> host from 0x80.
MOTOR = 0x01
HOST_HEARTBEAT = 0x02
SENSOR = 0x81
BOARD_HEARTBEAT = 0x82
ERROR = 0x83

_MOTOR = struct.Struct('<Hhh')                 # seq, left mm/s, right mm/s
_HEARTBEAT = struct.Struct('<IB')              # uptime ms, flags
_SENSOR = struct.Struct(f'<HI{NUM_IR}HHHiiB')  # seq, time ms, ir raw, 2 light raw, enc l/r, status
_ERROR_HEAD = struct.Struct('<B')              # code, then up to ERROR_TEXT_MAX bytes of ASCII
ERROR_TEXT_MAX = 32

# Payload length per type: a fixed size, or (min, max) for the error report.
PAYLOAD_SIZES = {
    MOTOR: (_MOTOR.size, _MOTOR.size),
    HOST_HEARTBEAT: (_HEARTBEAT.size, _HEARTBEAT.size),
    SENSOR: (_SENSOR.size, _SENSOR.size),
    BOARD_HEARTBEAT: (_HEARTBEAT.size, _HEARTBEAT.size),
    ERROR: (_ERROR_HEAD.size, _ERROR_HEAD.size + ERROR_TEXT_MAX),
}

IR_FAULT = 0xFFFF
"""Raw infrared value the board sends for a sensor it could not read."""

MAX_TRACK_MM_S = 32767

# Board error codes (ERROR frame).
ERROR_CODES = {
    1: 'bad_frame',          # the board received a frame with a bad CRC or length
    2: 'motor_fault',        # driver over-current or over-temperature
    3: 'watchdog_stop',      # no MOTOR frame for 250 ms: the board stopped the motors
    4: 'sensor_fault',       # an ADC or light-sensor read failed
    5: 'brownout',           # supply voltage low; the board reset
}


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE; crc16(b'123456789') == 0x29B1."""
    return binascii.crc_hqx(data, 0xFFFF)


def encode(msg_type: int, payload: bytes) -> bytes:
    lo, hi = PAYLOAD_SIZES.get(msg_type, (0, 255))
    if not lo <= len(payload) <= hi:
        raise ValueError(
            f'message type 0x{msg_type:02x}: payload of {len(payload)} bytes, expected {lo}-{hi}')
    body = bytes((msg_type, len(payload))) + payload
    return SYNC + body + struct.pack('<H', crc16(body))


@dataclass(frozen=True)
class MotorCommand:
    seq: int
    left_mm_s: int
    right_mm_s: int


@dataclass(frozen=True)
class Heartbeat:
    uptime_ms: int
    flags: int
    from_board: bool


@dataclass(frozen=True)
class SensorPacket:
    seq: int
    time_ms: int              # board clock, wraps at 2**32
    ir_raw: tuple             # NUM_IR ADC counts (IR_FAULT = unreadable)
    light_right_raw: int
    light_ceiling_raw: int
    enc_left: int             # cumulative counts, int32, wraps
    enc_right: int
    status: int


@dataclass(frozen=True)
class ErrorReport:
    code: int
    text: str

    @property
    def name(self) -> str:
        return ERROR_CODES.get(self.code, f'unknown_{self.code}')


def encode_motor(cmd: MotorCommand) -> bytes:
    return encode(MOTOR,
                  _MOTOR.pack(cmd.seq & 0xFFFF, _clamp16(cmd.left_mm_s), _clamp16(cmd.right_mm_s)))


def encode_heartbeat(hb: Heartbeat) -> bytes:
    return encode(BOARD_HEARTBEAT if hb.from_board else HOST_HEARTBEAT,
                  _HEARTBEAT.pack(hb.uptime_ms & 0xFFFFFFFF, hb.flags & 0xFF))


def encode_sensor(pkt: SensorPacket) -> bytes:
    return encode(SENSOR, _SENSOR.pack(pkt.seq & 0xFFFF, pkt.time_ms & 0xFFFFFFFF, *pkt.ir_raw,
                                       pkt.light_right_raw, pkt.light_ceiling_raw,
                                       _wrap32(pkt.enc_left), _wrap32(pkt.enc_right),
                                       pkt.status & 0xFF))


def encode_error(report: ErrorReport) -> bytes:
    text = report.text.encode('ascii', 'replace')[:ERROR_TEXT_MAX]
    return encode(ERROR, _ERROR_HEAD.pack(report.code & 0xFF) + text)


def _clamp16(value: int) -> int:
    return max(-MAX_TRACK_MM_S, min(MAX_TRACK_MM_S, int(value)))


def _wrap32(value: int) -> int:
    """Two's-complement int32 of an unbounded counter, as the board's register holds it."""
    return ((int(value) + 2**31) % 2**32) - 2**31


def decode_payload(msg_type: int, payload: bytes):
    """The message object of a frame whose length and CRC have been checked."""
    if msg_type == MOTOR:
        return MotorCommand(*_MOTOR.unpack(payload))
    if msg_type in (HOST_HEARTBEAT, BOARD_HEARTBEAT):
        uptime, flags = _HEARTBEAT.unpack(payload)
        return Heartbeat(uptime, flags, from_board=msg_type == BOARD_HEARTBEAT)
    if msg_type == SENSOR:
        fields = _SENSOR.unpack(payload)
        return SensorPacket(seq=fields[0], time_ms=fields[1], ir_raw=tuple(fields[2:2 + NUM_IR]),
                            light_right_raw=fields[2 + NUM_IR],
                            light_ceiling_raw=fields[3 + NUM_IR],
                            enc_left=fields[4 + NUM_IR], enc_right=fields[5 + NUM_IR],
                            status=fields[6 + NUM_IR])
    if msg_type == ERROR:
        return ErrorReport(payload[0], payload[1:].decode('ascii', 'replace'))
    raise ValueError(f'unknown message type 0x{msg_type:02x}')


@dataclass
class ParserStats:
    frames_ok: int = 0
    bad_checksum: int = 0     # header and length plausible, CRC wrong (also: a frame cut short)
    bad_header: int = 0       # sync found, but unknown type or a length that type cannot have
    garbage_bytes: int = 0    # bytes skipped while looking for a sync pair

    @property
    def frames_dropped(self) -> int:
        return self.bad_checksum + self.bad_header


class StreamParser:
    """Turns a byte stream into messages, dropping and counting whatever is corrupt.

    Bytes may arrive in any chunking. On a bad header or a bad CRC only the first
    sync byte is discarded and the search restarts right after it, so a good
    frame that follows a truncated one (whose claimed length swallowed the good
    frame's start) is still found. Memory is bounded: at most one frame is
    buffered beyond what has been examined.
    """

    MAX_FRAME = HEADER_SIZE + 255 + CRC_SIZE

    def __init__(self, accept_types=(SENSOR, BOARD_HEARTBEAT, ERROR)):
        self._buf = bytearray()
        self._accept = frozenset(accept_types)
        self.stats = ParserStats()

    def reset(self):
        """Forget a partial frame (the port was closed); the counters stay."""
        self._buf.clear()

    def feed(self, data: bytes) -> list:
        self._buf += data
        out = []
        buf = self._buf
        while True:
            start = buf.find(SYNC)
            if start < 0:
                # Keep a trailing 0xAA: it may be the first half of a sync pair.
                keep = 1 if buf[-1:] == SYNC[:1] else 0
                self.stats.garbage_bytes += len(buf) - keep
                del buf[:len(buf) - keep]
                break
            if start:
                self.stats.garbage_bytes += start
                del buf[:start]
            if len(buf) < HEADER_SIZE:
                break
            msg_type, length = buf[2], buf[3]
            sizes = PAYLOAD_SIZES.get(msg_type)
            if msg_type not in self._accept or not sizes[0] <= length <= sizes[1]:
                self.stats.bad_header += 1
                del buf[:1]
                continue
            end = HEADER_SIZE + length + CRC_SIZE
            if len(buf) < end:
                break
            body = bytes(buf[2:HEADER_SIZE + length])
            (crc,) = struct.unpack_from('<H', buf, HEADER_SIZE + length)
            if crc != crc16(body):
                self.stats.bad_checksum += 1
                del buf[:1]
                continue
            del buf[:end]
            self.stats.frames_ok += 1
            out.append(decode_payload(msg_type, body[2:]))
        return out
