"""The tick protocol of the EMOBOT graph (docs/interfaces.md), without ROS.

The sensor source publishes tick k stamped t_k; every stage computes its answer
to tick k from inputs stamped t_k and stamps it t_k; the last answer, the
stamped cmd_vel, lets the source step. Two objects hold all of it:

- `TickStage`, for a node between the source and the actuators (virtual_sensors,
  ivs, selector, behaviours): it pairs its input streams by stamp (lockstep) or
  takes the trigger with the latest of the others (real time), computes each
  stamp once, and answers a stamp seen again with the answer it gave;
- `LockstepSource`, for the source (the simulator at --speed max): it awaits the
  answer to the tick it published, says when to publish the tick again (an
  answer lost or late), recognises the answer by its stamp, and holds the next
  step while the recorder is too far behind (pacing).

Both take the time from their callers (`now`, wall seconds), so the tests drive
them with made-up clocks and no DDS.
"""
from collections import OrderedDict
from dataclasses import dataclass
from typing import Optional

HISTORY = 16
"""Stamps whose answers (and whose incomplete input sets) a stage keeps."""

STAMP_TOLERANCE = 0.5e-3
"""Seconds within which two stamps name the same tick (ticks are 50 ms apart by default;
a stamp goes through builtin_interfaces/Time, whose nanoseconds round)."""


def same_tick(a: float, b: float) -> bool:
    return abs(a - b) <= STAMP_TOLERANCE


@dataclass(frozen=True)
class Answer:
    """What a stage gives for one message: the answer to publish for `stamp`.

    `repeat` is True for a stamp answered before (the source published its tick
    again): the answer is the one given then, computed once only."""
    stamp: float
    value: object
    repeat: bool = False


class TickStage:
    """One computation per stamp, from the inputs of that stamp.

    `streams` name the node's inputs, `trigger` the one whose arrival (real time)
    or whose repetition (both modes) starts an answer. With `lockstep`, a stamp
    is computed once every stream has brought a value for it; without, at each
    trigger message, with the newest value of each other stream (None for a
    stream that has brought nothing yet). A trigger message whose stamp was
    answered gets that answer again (`Answer.repeat`); a message of another
    stream with an answered stamp changes nothing. A complete stamp older than
    the newest answered one is computed like any other (time went back: the
    source restarted), unless `drop_late`, which drops it.
    """

    def __init__(self, streams=('input',), trigger: Optional[str] = None, lockstep: bool = True,
                 drop_late: bool = False, history: int = HISTORY):
        self.streams = tuple(streams)
        if not self.streams or len(set(self.streams)) != len(self.streams):
            raise ValueError(f'TickStage streams must be distinct names, got {list(self.streams)}')
        self.trigger = self.streams[0] if trigger is None else trigger
        if self.trigger not in self.streams:
            raise ValueError(
                f'trigger {self.trigger!r} is not one of the streams {list(self.streams)}')
        if history < 1:
            raise ValueError(f'TickStage history must be at least 1, got {history}')
        self.lockstep = lockstep
        self.drop_late = drop_late
        self._history = history
        self._answers = OrderedDict()   # stamp -> answer, oldest first
        self._pending = {}              # stamp -> {stream: value} (lockstep)
        self._latest = {}               # stream -> newest value (real time)
        self.newest = None              # the newest stamp answered

    def offer(self, stream: str, stamp: float, value, compute) -> Optional[Answer]:
        """Take one message; return the Answer to publish, or None (nothing to publish yet).

        `compute(stamp, inputs)` is called at most once per stamp, with {stream: value};
        a None it returns is no answer (nothing is kept, a repetition computes again)."""
        if stream not in self.streams:
            raise ValueError(f'unknown stream {stream!r} (streams: {list(self.streams)})')
        if not self.lockstep and stream != self.trigger:
            self._latest[stream] = value        # for the next trigger, whatever tick it came with
            return None
        if stamp in self._answers:
            if stream == self.trigger:
                return Answer(stamp, self._answers[stamp], repeat=True)
            return None
        if self.lockstep:
            inputs = self._collect(stream, stamp, value)
        else:
            self._latest[stream] = value
            inputs = {name: self._latest.get(name) for name in self.streams}
        if inputs is None:
            return None
        if self.drop_late and self.newest is not None and stamp < self.newest:
            return None
        answer = compute(stamp, inputs)
        if answer is None:
            return None
        self._answers[stamp] = answer
        while len(self._answers) > self._history:
            self._answers.popitem(last=False)
        self.newest = stamp
        return Answer(stamp, answer)

    def _collect(self, stream, stamp, value):
        slot = self._pending.setdefault(stamp, {})
        slot[stream] = value
        while len(self._pending) > self._history:
            del self._pending[min(self._pending)]
        if len(slot) < len(self.streams):
            return None
        for old in [s for s in self._pending if s <= stamp]:
            del self._pending[old]
        return slot

    def answer_of(self, stamp: float):
        """The answer given for `stamp`, or None."""
        return self._answers.get(stamp)


REPEAT, STEP = 'repeat', 'step'
"""What LockstepSource.poll asks of the source: publish the tick again, or step now."""


class LockstepSource:
    """The sensor source's half of the tick protocol in lockstep.

    The source calls `published(stamp, now)` for each tick it sends, `answer(stamp)`
    for each cmd_vel (True: it answers the awaited tick, apply its command), then
    `release(now)` (True: step now), `progress(stamp, now)` for each recorder/progress
    report (True: a held step may go now) and `poll(now)` from a timer (REPEAT: publish
    the awaited tick again; STEP: the recorder fell silent, step without pacing).

    Stamps name ticks (tick = round(stamp * rate)). With max_recorder_lag L > 0 tick k+1
    is published only when k+1 <= r + L, r the tick the recorder reported last (-1 before
    any report); a source held for recorder_timeout wall seconds without a report gives
    pacing up for the rest of the run (`pacing_given_up`).
    """

    def __init__(self, rate: float, answer_timeout: float, max_recorder_lag: int = 0,
                 recorder_timeout: float = 10.0):
        if not rate > 0 or not answer_timeout > 0:
            raise ValueError('LockstepSource needs rate > 0 and answer_timeout > 0, '
                             f'got {rate}, {answer_timeout}')
        self.rate = rate
        self.answer_timeout = answer_timeout
        self.max_recorder_lag = int(max_recorder_lag)
        self.recorder_timeout = recorder_timeout
        self.awaiting = None        # the stamp of the tick whose answer is awaited
        self.current = None         # the stamp of the tick published last
        self.deadline = 0.0
        self.repeats = 0            # times the current tick was published again
        self.held_since = None      # wall time a step has been held for the recorder since
        self.recorded_tick = -1
        self.recorder_heard = 0.0
        self.pacing_given_up = False

    def tick_of(self, stamp: float) -> int:
        return round(stamp * self.rate)

    def published(self, stamp: float, now: float) -> None:
        if self.current is None or not same_tick(stamp, self.current):
            self.repeats = 0
        self.current = self.awaiting = stamp
        self.deadline = now + self.answer_timeout

    def answer(self, stamp: float) -> bool:
        """A cmd_vel stamped `stamp`: True when it answers the awaited tick (answers to a
        tick already stepped past, e.g. to a repeated one, are False)."""
        if self.awaiting is None or not same_tick(stamp, self.awaiting):
            return False
        self.awaiting = None
        return True

    def release(self, now: float) -> bool:
        """After an answer: True to step now; False while the recorder holds the next tick."""
        if self.max_recorder_lag and not self.pacing_given_up and self.current is not None:
            if self.tick_of(self.current) + 1 > self.recorded_tick + self.max_recorder_lag:
                if self.held_since is None:
                    self.held_since = now
                return False
        self.held_since = None
        return True

    def progress(self, stamp: float, now: float) -> bool:
        """The recorder has written /clock up to `stamp`: True when a held step may go now."""
        self.recorded_tick = max(self.recorded_tick, self.tick_of(stamp))
        self.recorder_heard = now
        return self.held_since is not None and self.release(now)

    def poll(self, now: float) -> Optional[str]:
        if self.held_since is not None:
            if now - max(self.held_since, self.recorder_heard) >= self.recorder_timeout:
                self.pacing_given_up = True
                self.held_since = None
                return STEP
            return None
        if self.awaiting is not None and now >= self.deadline:
            self.repeats += 1
            return REPEAT
        return None

    def stop(self) -> None:
        """The run is over: await nothing more."""
        self.awaiting = None
        self.held_since = None
