"""A scripted input sequence for the IVS: a plausible 20 minutes of virtual sensor readings.

Until a full simulated run is recorded, docs/ivs.md's plot and the rate-invariance test run on this
script: the robot alternates bouts of moving and resting, finds a food light now and then while
moving, goes home every few minutes and rests there, and meets short bursts of Distraction while
moving (about as often as virtual_sensors_node reports them for a robot wandering in the default
world). Episode boundaries lie on a 0.1 s grid, so sampling at 10 Hz, 20 Hz or 50 Hz sees exactly
the same switching times.

    ivs_scenario [--duration 1200] [--rate 20] [--seed 1] > in.csv
"""
import argparse
import random
import sys

from emobot_common.contract import VIRTUAL_SENSORS

from emobot_ivs.value_sets import Inputs

GRID = 10   # episode boundaries on a 1/GRID s grid


def _on_grid(rng, lo, hi):
    return rng.randint(round(lo * GRID), round(hi * GRID))


def episodes(duration: float = 1200.0, seed: int = 1) -> dict:
    """{sensor: [(start, end)]} in ticks of 1/GRID s, each sensor true on [start, end)."""
    rng = random.Random(seed)
    end = round(duration * GRID)
    out = {name: [] for name in VIRTUAL_SENSORS}
    now, next_home = 0, _on_grid(rng, 200, 350)
    while now < end:
        if now >= next_home:                         # a visit home, resting there
            stay = _on_grid(rng, 20, 40)
            out['home'].append((now, now + stay))
            now, next_home = now + stay, now + stay + _on_grid(rng, 200, 350)
            continue
        bout = _on_grid(rng, 30, 90)                 # moving, at times distracted or near a light
        out['active'].append((now, now + bout))
        for name, gap, length in (('distraction', (20, 90), (0.5, 2)), ('food', (5, 30), (1, 3))):
            t = now + _on_grid(rng, *gap)
            while t < now + bout:
                span = _on_grid(rng, *length)
                out[name].append((t, min(t + span, now + bout)))
                t += span + _on_grid(rng, *gap)
        now += bout + _on_grid(rng, 10, 40)          # then resting
    return {name: [(a / GRID, min(b, end) / GRID) for a, b in spans if a < end]
            for name, spans in out.items()}


def sample(spans: dict, rate: float, duration: float) -> list:
    """[(t, Inputs)] at t = k/rate; row k holds the inputs of (t_(k-1), t_k],
    taken at its midpoint."""
    rows = []
    for k in range(int(round(duration * rate)) + 1):
        t = k / rate
        mid = (k - 0.5) / rate
        rows.append(
            (t, Inputs(*(any(a <= mid < b for a, b in spans[name]) for name in VIRTUAL_SENSORS))))
    return rows


def format_inputs(rows) -> str:
    lines = [','.join(('t',) + VIRTUAL_SENSORS)]
    lines += [','.join([repr(t)] + [str(int(getattr(x, name))) for name in VIRTUAL_SENSORS])
              for t, x in rows]
    return '\n'.join(lines) + '\n'


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='ivs_scenario', description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=1200.0, help='seconds (default 1200)')
    parser.add_argument('--rate', type=float, default=20.0, help='rows per second (default 20)')
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args(argv)
    if not (args.duration > 0 and args.rate > 0):
        parser.error('--duration and --rate must be positive')
    sys.stdout.write(
        format_inputs(sample(episodes(args.duration, args.seed), args.rate, args.duration)))
    return 0
