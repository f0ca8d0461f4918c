"""The line protocol: encoding, the CRC, and the streaming parser's resync and counters."""
import random

import pytest

from emobot_driver import protocol

PACKET = protocol.SensorPacket(seq=7, time_ms=123456, ir_raw=tuple(range(100, 118)),
                               light_right_raw=321, light_ceiling_raw=65000, enc_left=-5,
                               enc_right=2**31 - 1, status=3)


def test_crc_is_ccitt_false():
    assert protocol.crc16(b'123456789') == 0x29B1


def test_every_message_round_trips():
    board = protocol.StreamParser()
    host = protocol.StreamParser(accept_types=(protocol.MOTOR, protocol.HOST_HEARTBEAT))
    error = protocol.ErrorReport(3, 'watchdog')
    beat = protocol.Heartbeat(99, 1, from_board=True)
    assert board.feed(protocol.encode_sensor(PACKET) + protocol.encode_error(error)
                      + protocol.encode_heartbeat(beat)) == [PACKET, error, beat]
    cmd = protocol.MotorCommand(65535, -250, 300)
    host_beat = protocol.Heartbeat(5, 0, from_board=False)
    assert (host.feed(protocol.encode_motor(cmd)
                      + protocol.encode_heartbeat(host_beat)) == [cmd, host_beat])
    assert board.stats.frames_dropped == host.stats.frames_dropped == 0


def test_sensor_frame_layout_is_the_documented_one():
    frame = protocol.encode_sensor(PACKET)
    assert len(frame) == 61                       # docs/driver-protocol.md: 2 + 1 + 1 + 55 + 2
    assert frame[:4] == bytes((0xAA, 0x55, 0x81, 55))
    assert frame[4:6] == (7).to_bytes(2, 'little')
    payload = frame[4:-2]
    # The offsets of the table in docs/driver-protocol.md.
    assert payload[2:6] == (123456).to_bytes(4, 'little')
    assert (payload[6:8] == (100).to_bytes(2, 'little')
            and payload[40:42] == (117).to_bytes(2, 'little'))
    assert (payload[42:44] == (321).to_bytes(2, 'little')
            and payload[44:46] == (65000).to_bytes(2, 'little'))
    assert payload[46:50] == (-5).to_bytes(4, 'little', signed=True)
    assert payload[50:54] == (2**31 - 1).to_bytes(4, 'little', signed=True)
    assert payload[54] == 3


def test_the_documented_motor_example():
    frame = protocol.encode_motor(protocol.MotorCommand(1, 100, -100))
    assert frame == bytes.fromhex('AA 55 01 06 01 00 64 00 9C FF 3D 42')  # docs/driver-protocol.md


def test_motor_speeds_saturate_instead_of_wrapping():
    host = protocol.StreamParser(accept_types=(protocol.MOTOR,))
    (cmd,) = host.feed(protocol.encode_motor(protocol.MotorCommand(1, 10**6, -10**6)))
    assert (cmd.left_mm_s, cmd.right_mm_s) == (32767, -32767)


def test_wrong_payload_size_is_refused_when_encoding():
    with pytest.raises(ValueError, match='payload'):
        protocol.encode(protocol.SENSOR, b'\x00' * 3)


def test_byte_by_byte_feeding_gives_the_same_messages():
    parser = protocol.StreamParser()
    stream = protocol.encode_sensor(PACKET) * 3
    out = []
    for byte in stream:
        out += parser.feed(bytes([byte]))
    assert out == [PACKET] * 3
    assert parser.stats.garbage_bytes == 0


def test_resyncs_after_garbage_that_contains_sync_bytes():
    parser = protocol.StreamParser()
    garbage = b'\x01\xaa\x02\xaa\x55\x77\x03\xaa'   # a false sync pair with an unknown type
    assert parser.feed(garbage + protocol.encode_sensor(PACKET)) == [PACKET]
    assert parser.stats.bad_header == 1
    assert parser.stats.frames_ok == 1
    # the 0xAA of the false start went with it
    assert parser.stats.garbage_bytes == len(garbage) - 1


def test_bad_checksum_is_dropped_and_the_next_frame_kept():
    parser = protocol.StreamParser()
    bad = bytearray(protocol.encode_sensor(PACKET))
    bad[20] ^= 0x01
    assert parser.feed(bytes(bad) + protocol.encode_sensor(PACKET)) == [PACKET]
    assert parser.stats.bad_checksum == 1


@pytest.mark.parametrize('keep', [3, 4, 10, 40, 60])
def test_a_truncated_frame_does_not_swallow_the_next_one(keep):
    parser = protocol.StreamParser()
    short = protocol.encode_sensor(PACKET)[:keep]
    assert parser.feed(short + protocol.encode_sensor(PACKET)) == [PACKET]
    # A header that arrived whole is rejected by its CRC; a lone sync pair is just skipped.
    assert parser.stats.bad_checksum == (1 if keep >= 4 else 0)


def test_a_wrong_length_is_rejected_without_waiting_for_it():
    parser = protocol.StreamParser()
    assert (parser.feed(protocol.SYNC + bytes((protocol.SENSOR, 200))
                        + protocol.encode_sensor(PACKET)) == [PACKET])
    assert parser.stats.bad_header == 1


def test_random_noise_never_raises_and_memory_stays_bounded():
    rng = random.Random(4)
    parser = protocol.StreamParser()
    fed = found = 0
    for _ in range(300):
        found += len(parser.feed(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 80)))))
        if rng.random() < 0.3:
            fed += 1
            found += len(parser.feed(protocol.encode_sensor(PACKET)))
        assert len(parser._buf) <= protocol.StreamParser.MAX_FRAME
    # A false start in the noise can delay a good frame but never lose it: only one
    # byte is dropped per rejected start. (The noise fed last may still hold one back.)
    found += len(parser.feed(bytes(protocol.StreamParser.MAX_FRAME)))
    assert found == fed > 50
    assert parser.stats.garbage_bytes > 0


def test_host_frames_are_not_accepted_by_the_host_parser():
    parser = protocol.StreamParser()
    assert parser.feed(protocol.encode_motor(protocol.MotorCommand(1, 2, 3))) == []
    assert parser.stats.bad_header == 1
