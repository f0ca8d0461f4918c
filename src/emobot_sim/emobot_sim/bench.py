"""Speed of the headless core: real-time factor and the cost of the bare physics step.

`measure()` is what `scripts/emobot bench` reports for the simulator; `sim_bench`
prints it. Both figures are CPU time of this process (time.process_time), so a
busy machine stretches them less than wall time would; the wall-clock factor is
reported beside them.
"""
import argparse
import json
import math
import sys
import time

from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world


def _drive(frame):
    """A cheap reactive command, so the robot moves through the arena and the rays see
    changing walls."""
    front = min(frame.ranges[0], frame.ranges[1], frame.ranges[17])
    return (0.05, 1.5) if front < 0.4 else (0.2, 0.3 * math.sin(frame.stamp))


def measure(world: str = 'default', sim_seconds: float = 120.0, physics_steps: int = 20000,
            seed: int = 0, physics_rate: float = 100.0, sensor_rate: float = 20.0) -> dict:
    """Run the core for sim_seconds (all sensors every tick), then physics_steps bare steps."""
    sim = Simulator(load_world(world), seed=seed, physics_rate=physics_rate,
                    sensor_rate=sensor_rate)
    ticks = int(round(sim_seconds * sensor_rate))
    frame = sim.observe()
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for _ in range(ticks):
        frame = sim.step(*_drive(frame))
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    cpu0 = time.process_time()
    for _ in range(physics_steps):
        sim.step_physics(0.1, 0.5)
    physics = time.process_time() - cpu0
    return {
        'world': world,
        'sim_seconds': sim.period * ticks,
        'physics_rate': physics_rate,
        'sensor_rate': sensor_rate,
        'num_ir': len(frame.ranges),
        'contacts': sim.contacts,
        'real_time_factor': sim.period * ticks / cpu if cpu > 0 else math.inf,
        'real_time_factor_wall': sim.period * ticks / wall if wall > 0 else math.inf,
        'tick_cost_us': cpu / ticks * 1e6,
        'physics_step_us': physics / physics_steps * 1e6,
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--world', default='default')
    parser.add_argument('--seconds', type=float, default=120.0,
                        help='simulated seconds to run (default 120)')
    parser.add_argument('--json', action='store_true', help='print the result as JSON')
    args = parser.parse_args(argv)
    try:
        result = measure(args.world, args.seconds)
    except ValueError as exc:
        print(f'sim_bench: {exc}', file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"headless core, world {result['world']}, {result['num_ir']} IR at "
              f"{result['sensor_rate']:g} Hz, physics {result['physics_rate']:g} Hz: "
              f"{result['real_time_factor']:.0f}x real time (CPU), "
              f"{result['real_time_factor_wall']:.0f}x (wall); "
              f"one tick {result['tick_cost_us']:.0f} us; "
              f"bare physics step {result['physics_step_us']:.1f} us")
    return 0
