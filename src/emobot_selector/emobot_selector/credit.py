"""Which decision a reinforcement is credited to (paper §6.2, Fig. 11).

A reward for finding Food says the behaviour that led there was good, which is the
one active a little *before* the discovery: the Food experiment credits the pair
of 1.5 s earlier. The periodic punishment of the same experiment hits the current
pair. The history keeps (time, key, behaviour) of every decision tick for the
longest delay in use; `at(t - delay)` is the entry that was active then.
"""
from bisect import bisect_right
from collections import deque


class History:
    def __init__(self, horizon: float):
        self.horizon = max(0.0, horizon)
        self._entries = deque()    # (time, key, behaviour index), time increasing

    def record(self, t: float, key, behaviour: int):
        self._entries.append((t, key, behaviour))
        # keep one entry older than the horizon: it is what was active at t - horizon
        while len(self._entries) > 1 and self._entries[1][0] <= t - self.horizon:
            self._entries.popleft()

    def at(self, t: float):
        """The entry active at time t (the last one recorded at or before t);
        the oldest if t is earlier."""
        if not self._entries:
            return None
        times = [entry[0] for entry in self._entries]
        i = bisect_right(times, t) - 1
        return self._entries[max(i, 0)]

    def since(self, t: float) -> list:
        """Entries recorded after time t, oldest first (for discounted credit)."""
        return [entry for entry in self._entries if entry[0] > t]

    def entries(self) -> list:
        return list(self._entries)

    def restore(self, entries):
        self._entries = deque((float(t), key, int(behaviour)) for t, key, behaviour in entries)

    def clear(self):
        self._entries.clear()

    def __len__(self):
        return len(self._entries)
