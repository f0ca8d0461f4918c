"""Pairing messages of several streams by their stamp.

Under the tick protocol (docs/interfaces.md) every input of a tick carries the
tick's stamp. In lockstep a node must compute tick k from the inputs of tick k
only, whatever order DDS delivered them in: `StampSync(lockstep=True)` returns a
complete set once every stream has a value for one stamp. In real time a node
computes as soon as its trigger stream arrives, with the latest value of the
others: `StampSync(lockstep=False)`.
"""


class StampSync:
    def __init__(self, streams, trigger, lockstep: bool, max_pending: int = 16):
        if trigger not in streams:
            raise ValueError(f'trigger {trigger!r} is not one of the streams {list(streams)}')
        self.streams = tuple(streams)
        self.trigger = trigger
        self.lockstep = lockstep
        self._pending = {}          # stamp -> {stream: value}
        self._latest = {}           # stream -> value
        self._max_pending = max_pending

    def add(self, stream: str, stamp: float, value):
        """Add one message; return {stream: value} (and the stamp) when a set is ready, else None."""
        if stream not in self.streams:
            raise ValueError(f'unknown stream {stream!r}')
        self._latest[stream] = value
        if not self.lockstep:
            if stream != self.trigger:
                return None
            return stamp, {name: self._latest.get(name) for name in self.streams}
        slot = self._pending.setdefault(stamp, {})
        slot[stream] = value
        while len(self._pending) > self._max_pending:
            del self._pending[min(self._pending)]
        if len(slot) < len(self.streams):
            return None
        for old in [s for s in self._pending if s <= stamp]:
            del self._pending[old]
        return stamp, slot

    def latest(self, stream: str):
        return self._latest.get(stream)
