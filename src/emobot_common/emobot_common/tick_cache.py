"""Outputs of recently processed ticks, for the re-publish rule of the tick protocol.

In lockstep the simulator re-publishes tick k with the same stamps when its
answer does not come in time (docs/interfaces.md, tick protocol step 6). A node
that sees a stamp it has already processed must send the same output again and
must not integrate or learn twice; this cache holds the outputs of the last few
stamps so that it can.
"""
from collections import OrderedDict


class TickCache:
    def __init__(self, size: int = 16):
        if size < 1:
            raise ValueError('TickCache size must be at least 1')
        self._size = size
        self._outputs = OrderedDict()   # stamp -> output, oldest first

    def get(self, stamp: float):
        """The output already computed for `stamp`, or None."""
        return self._outputs.get(stamp)

    def put(self, stamp: float, output):
        self._outputs[stamp] = output
        self._outputs.move_to_end(stamp)
        while len(self._outputs) > self._size:
            self._outputs.popitem(last=False)
