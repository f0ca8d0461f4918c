"""The internal value system: one update per input, and Δt from the inputs' stamps.

`InternalValueSystem.step(dt, inputs)` is the core the node, ivs_replay and the
experiments share. The inputs of a step hold over the whole interval Δt that ends
with it (a zero-order hold, as in ivs_replay's CSV: the inputs of row k hold over
(t_(k-1), t_k]). Food's fixed reduction applies on the step where Food goes from 0
to 1; before the first step Food counts as 0.

`update_rate` is an integration rate, not a publishing rate: an interval Δt is
integrated in ceil(Δt·update_rate) equal sub-steps. The drives are piecewise linear,
so they come out the same whatever the split; the emotions are integrated by Euler
steps, and bounding the step keeps them (nearly) independent of the input rate. No
input is ever skipped, so a short Food or Home reading is never lost, and every
input gets exactly one output, as the tick protocol requires.
"""
import math

from emobot_ivs.parameters import resolve
from emobot_ivs.value_sets import VALUE_SETS, Inputs


class InternalValueSystem:
    def __init__(self, params: dict = None):
        """`params`: {node parameter name: value}; missing ones take their defaults;
        all are checked."""
        self.params = resolve(params or {})
        self.value_set = VALUE_SETS[self.params['value_set']]
        self.names = self.value_set.names
        self.values = self.value_set.initial(self.params)
        self._food = False

    def step(self, dt: float, inputs: Inputs) -> tuple:
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f'time step must be finite and >= 0, got {dt}')
        food_edge = inputs.food and not self._food
        self._food = inputs.food
        count = max(1, math.ceil(dt * self.params['update_rate'] - 1e-9))
        h = dt / count
        for i in range(count):
            self.values = self.value_set.step(self.values, h, inputs, food_edge and i == 0,
                                              self.params)
        return self.values


class TickIntegrator:
    """The IVS driven by stamped inputs: Δt = this stamp − the previous one (0 for the first).

    `on_input` returns (values, status): status 'new' after a step, 'stale' for a
    stamp older than the last one (the current values, no step: time does not run
    backwards). A stamp seen again is the tick protocol's business
    (emobot_common.tick_protocol.TickStage answers it without a second call).
    """

    def __init__(self, ivs: InternalValueSystem):
        self.ivs = ivs
        self._last = None

    def on_input(self, stamp: float, inputs: Inputs):
        if self._last is not None and stamp < self._last:
            return self.ivs.values, 'stale'
        values = self.ivs.step(0.0 if self._last is None else stamp - self._last, inputs)
        self._last = stamp
        return values, 'new'
