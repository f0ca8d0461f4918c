"""The serial port, read by a thread of its own so that the node never polls.

The thread blocks in the port's read and hands each chunk (or the exception
that ended it) to the node through `wake()`, a callable that must be safe to
call from another thread (the node passes an rclpy guard condition's
trigger); the node then drains `pending` in its executor thread. Writes and
closing happen in the node's thread; pyserial allows a read in one thread and
a write in another, and `cancel_read` unblocks the read for closing.
"""
import collections
import threading

import serial

READ_WAIT = 0.1     # s the reading thread blocks before it checks whether it should stop
# A host frame is at most 13 bytes; a write that cannot finish in this time means the device
# stopped draining its buffer, which counts as a lost link. Generous, because pyserial also
# raises it when the writing thread was merely descheduled that long (a loaded host); and not
# 0, with which pyserial returns partial writes silently and spins on a full buffer.
WRITE_TIMEOUT = 0.5


class SerialLink:
    def __init__(self, port: str, baud: int, wake):
        """Open the port (raises serial.SerialException / OSError / ValueError)
        and start reading."""
        self._serial = serial.Serial(port, baud, timeout=READ_WAIT, write_timeout=WRITE_TIMEOUT,
                                     exclusive=True)
        self.pending = collections.deque()  # bytes chunks, and at the end possibly an exception
        self._wake = wake
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._read, name=f'serial-{port}', daemon=True)
        self._thread.start()

    def _read(self):
        while not self._stop.is_set():
            try:
                data = self._serial.read(max(self._serial.in_waiting, 1))
            except (serial.SerialException, OSError, TypeError) as exc:
                # (pyserial raises TypeError when the port is closed under a blocked read.)
                if not self._stop.is_set():
                    self.pending.append(
                        exc if not isinstance(exc, TypeError) else OSError(str(exc)))
                    self._wake()
                return
            if data:
                self.pending.append(data)
                self._wake()

    def write(self, frame: bytes):
        self._serial.write(frame)

    def close(self):
        self._stop.set()
        try:
            self._serial.cancel_read()
        except (serial.SerialException, OSError):
            pass
        self._thread.join(timeout=2.0 * READ_WAIT + 1.0)
        try:
            self._serial.close()
        except (serial.SerialException, OSError):
            pass
