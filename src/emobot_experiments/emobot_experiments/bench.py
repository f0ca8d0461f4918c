"""`bench [--json FILE]`: how fast EMOBOT runs, measured side by side in one run.

- headless_rtf: the closed loop of all cores in one process (closed_loop.py), default
  world, Fig. 10 selector; physics_only_rtf: the simulator's bare physics step alone
  (Simulator.step_physics, no sensing); simulator_rtf: physics plus the sensors.
  headless_profile: where the headless loop's time goes, by package (cProfile);
  headless_stage_us: CPU µs per tick of each stage of the loop (headless_stages).
- lockstep_rtf: the real node graph, one process per node over DDS, `scripts/emobot run
  --speed max --no-record --no-foxglove` for D simulated seconds, timed from the
  simulator's first tick to its end_time by the stamps of its log lines, so that the
  start-up of the processes is left out (lockstep_rtf_incl_startup is D over the wall
  time of the whole run, lockstep_startup_s the rest of it: start-up and shutdown).
- composed_lockstep_rtf: the same graph with `--compose`, every node an rclpy node of one
  process on one executor (emobot_bringup.compose), measured the same way.
- pingpong_rtt_ms: two bare rclpy processes bouncing one message at a time in the same
  run; a lockstep tick is five such one-way hops, so pingpong_floor_tick_ms = 2.5 x its
  p50 is the floor of a tick over DDS between processes, and lockstep_tick_over_floor /
  composed_lockstep_tick_over_floor say how many times that floor a tick of each graph takes.
- realtime_latency_p50_ms / _p99_ms / _max_ms: at real time (`--speed 1`), from the
  arrival of a tick's sensor message to the arrival of the cmd_vel stamped with it
  (latency_probe_node.py); realtime_stalls: the ticks above 5 ms, each put down to the
  probe's garbage collection, scheduling, or unknown by the evidence (stalls.py).
- recorder_msgs_per_s, recorder_dropped: a lockstep run with the recorder on; its
  tally (recorder_tally.json) says what it wrote and what it missed. The simulator
  waits for the recorder in such a run (max_recorder_lag), so the rate is the
  recorder's own throughput, per wall second of the whole run, start-up included
  (a lower bound).
- sweep_seeds_per_minute_pool / _ray: seeds of a short experiment (homeostasis,
  --headless-duration simulated s a seed, 6 seeds) finished per wall minute through the experiment
  framework's local process pool and as Ray tasks on a local Ray instance, both with one
  worker per core (framework.PoolExecutor, RayExecutor). Ray's instance is started
  before the clock starts (a cluster runs already); its workers start inside the timing,
  as the pool's processes do.
A part that cannot run (no graph, a node failing) is reported under `errors` with
its reason and the others still run; the exit code is then 1.
"""
import argparse
import cProfile
import json
import os
import pstats
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

from emobot_common.files import write_json_atomic

from emobot_experiments.framework import machine_info

GOALS = {'headless_rtf': ('>=', 500.0), 'lockstep_rtf': ('>=', 25.0),
         'composed_lockstep_rtf': ('>=', 50.0), 'realtime_latency_p99_ms': ('<=', 5.0),
         'recorder_dropped': ('<=', 0)}
HOPS_PER_TICK = 5
"""One lockstep tick: sim -> virtual_sensors -> ivs -> selector -> behaviours -> sim (cmd_vel)."""
PARTS = ('headless', 'physics', 'simulator', 'profile', 'sweep', 'lockstep', 'composed_lockstep',
         'pingpong', 'realtime', 'recorder')
GRAPH_PARTS = PARTS[5:]
PACKAGES = ('emobot_sim', 'emobot_sensors', 'emobot_ivs', 'emobot_selector', 'emobot_behaviours',
            'emobot_experiments', 'emobot_common', 'pymunk', 'numpy')


class BenchError(RuntimeError):
    """A part of the benchmark could not run; the message says why."""


def _closed_loop(seed: int):
    from emobot_experiments.closed_loop import ClosedLoop
    from emobot_selector.selector import Selector, SelectorConfig
    return ClosedLoop(Selector(SelectorConfig(), seed=seed), seed=seed)


def headless_rtf(duration: float, seed: int = 1) -> float:
    loop = _closed_loop(seed)
    start = time.perf_counter()
    loop.run(duration)
    return duration / (time.perf_counter() - start)


def headless_profile(duration: float, seed: int = 1) -> dict:
    """Share of the headless loop's own time (tottime) spent in each package's code."""
    loop = _closed_loop(seed)
    profiler = cProfile.Profile()
    profiler.runcall(loop.run, duration)
    stats = pstats.Stats(profiler).stats
    shares, total = {}, 0.0
    for (path, _, _), (_, _, tottime, _, _) in stats.items():
        total += tottime
        owner = next((pkg for pkg in PACKAGES if f'/{pkg}/' in path), 'other (builtins, C)')
        shares[owner] = shares.get(owner, 0.0) + tottime
    return {k: round(v / total, 3) for k, v in sorted(shares.items(), key=lambda kv: -kv[1])}


STAGES = (('sim_physics', 'sim', 'step_physics'), ('sim_sensing', 'sim', '_sense'),
          ('virtual_sensors', 'virtual', 'update'), ('ivs', 'ivs', 'on_input'),
          ('selector', 'selector', 'step'), ('bank', 'bank', 'step'),
          ('safety_memory', 'bank.safety.memory', 'update'),
          ('safety_apply', 'bank.safety', 'apply'))
"""The stages of headless_stages: (name, the loop's attribute holding the core, its method)."""


def headless_stages(duration: float, seed: int = 1) -> dict:
    """CPU µs per tick of each stage of the headless loop: every stage's method is wrapped, on the
    loop's own objects, in a thread-time clock. `bank_primitives` is the bank less the safety layer
    (memory update and apply), `loop` the tick less its stages (building the selector's
    observation, the weights, the Tick); `tick` is the whole tick. The clocks add about 1 µs a
    stage to `tick`."""
    loop = _closed_loop(seed)
    spent = dict.fromkeys([name for name, _, _ in STAGES] + ['tick'], 0.0)

    def timed(key, method):
        def call(*args, **kwargs):
            start = time.thread_time()
            try:
                return method(*args, **kwargs)
            finally:
                spent[key] += time.thread_time() - start
        return call
    for key, path, name in STAGES:
        owner = loop
        for attr in path.split('.'):
            owner = getattr(owner, attr)
        # an instance attribute shadows the method
        setattr(owner, name, timed(key, getattr(owner, name)))
    tick = timed('tick', loop.tick)
    end = loop.sim.time + duration - 1e-9
    ticks = 0
    while loop.sim.time < end:
        tick()
        ticks += 1
    us = {key: value / ticks * 1e6 for key, value in spent.items()}
    us['bank_primitives'] = us['bank'] - us['safety_memory'] - us['safety_apply']
    us['loop'] = us['tick'] - sum(us[key] for key in ('sim_physics', 'sim_sensing',
                                                        'virtual_sensors', 'ivs', 'selector',
                                                        'bank'))
    order = ('sim_physics', 'sim_sensing', 'virtual_sensors', 'ivs', 'selector', 'bank_primitives',
             'safety_memory', 'safety_apply', 'loop', 'tick')
    return {key: round(us[key], 1) for key in order}


def _simulator(seed: int):
    from emobot_sim.simulator import Simulator
    from emobot_sim.world import load_world
    return Simulator(load_world('default'), seed=seed)


def physics_only_rtf(duration: float, seed: int = 1) -> float:
    sim = _simulator(seed)
    steps = int(round(duration * sim.physics_rate))
    start = time.perf_counter()
    for _ in range(steps):
        sim.step_physics(0.1, 0.3)
    return duration / (time.perf_counter() - start)


def simulator_rtf(duration: float, seed: int = 1) -> float:
    sim = _simulator(seed)
    ticks = int(round(duration * sim.sensor_rate))
    start = time.perf_counter()
    for _ in range(ticks):
        sim.step(0.1, 0.3)
    return duration / (time.perf_counter() - start)


def sweep_seeds_per_minute(duration: float = 300.0, seeds: int = 6) -> dict:
    """Seeds a minute of homeostasis through the process pool and through a local Ray instance."""
    from emobot_experiments import homeostasis
    from emobot_experiments.framework import ExperimentError, PoolExecutor, Progress, RayExecutor
    tasks = homeostasis.tasks(dict(homeostasis.PARAMS, duration=duration), seeds)
    jobs = os.cpu_count() or 1
    rates = {}
    for key, executor in (('pool', PoolExecutor(jobs)),
                          ('ray', RayExecutor('local', num_cpus=jobs))):
        try:
            with executor:
                start = time.perf_counter()
                executor.map(homeostasis.run_task, tasks, Progress(seeds, key, enabled=False))
                wall = time.perf_counter() - start
        except ExperimentError as error:
            raise BenchError(f'sweep on {key}: {error}') from None
        rates[f'sweep_seeds_per_minute_{key}'] = round(seeds * 60.0 / wall, 1)
    return rates


# --- the node graph -----------------------------------------------------------------

def _root() -> str:
    root = os.environ.get('EMOBOT_ROOT')
    if not root:
        raise BenchError('EMOBOT_ROOT is not set: run this through `scripts/emobot bench`')
    return root


def _graph_env(domain_id: int) -> dict:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


def _executable(name: str) -> str:
    path = os.path.join(_root(), 'install', 'emobot_experiments', 'lib', 'emobot_experiments',
                        name)
    if not os.access(path, os.X_OK):
        raise BenchError(f'{path} is not installed (is the workspace built?)')
    return path


def _json_line(output: str, what: str) -> dict:
    for line in reversed(output.strip().splitlines()):
        if line.startswith('{'):
            return json.loads(line)
    raise BenchError(f'{what} printed no result: {output.strip()[-300:]!r}')


def pingpong_rtt_ms(count: int = 500, timeout: float = 60.0) -> dict:
    from emobot_bringup.domains import DomainLease
    with DomainLease() as domain_id:
        env = _graph_env(domain_id)
        pong = subprocess.Popen([_executable('bench_pingpong'), '--ros-args', '-p', 'role:=pong'],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True)
        try:
            ping = subprocess.run([_executable('bench_pingpong'), '--ros-args', '-p', 'role:=ping',
                                   '-p', f'count:={count}', '-p', f'timeout:={timeout}'],
                                  env=env, capture_output=True, text=True, timeout=timeout + 30.0)
        finally:
            pong.terminate()
            try:
                pong.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                pong.kill()
                pong.wait()
    result = _json_line(ping.stdout, 'bench_pingpong')
    if result.get('error') or not result['rtt_ms']:
        raise BenchError(f"ping-pong: {result.get('error') or 'no round trip'}")
    rtt = np.array(result['rtt_ms'])
    return {'p50': round(float(np.percentile(rtt, 50)), 3),
            'p99': round(float(np.percentile(rtt, 99)), 3),
            'mean': round(float(rtt.mean()), 3), 'count': int(rtt.size)}


def _run_graph(args, duration: float, domain_id: int, run_dir: str, timeout: float):
    command = [os.path.join(_root(), 'scripts', 'emobot'), 'run', '--duration', str(duration),
               '--domain-id', str(domain_id), '--run-dir', run_dir] + args
    start = time.perf_counter()
    try:
        done = subprocess.run(command, env=_graph_env(domain_id), capture_output=True, text=True,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        raise BenchError(f'`{" ".join(command)}` did not end within {timeout:g} s') from None
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise BenchError(f'`scripts/emobot run {" ".join(args)}` exited {done.returncode}: '
                         f'{done.stderr.strip()[-400:]}')
    return wall


TICKING = re.compile(r'^\[INFO\] \[(\d+\.\d+)\] \[sim\]: '
                     r'(lockstep: starting|end_time \S+ s reached after (\d+) ticks)')
"""The simulator's log lines of its first tick and of end_time (ROS log stamps: wall seconds)."""


def ticking_time(log_path: str) -> tuple:
    """(wall seconds from the first tick to end_time, ticks) from the simulator's log."""
    start = end = ticks = None
    try:
        with open(log_path, errors='replace') as stream:
            for line in stream:
                match = TICKING.match(line)
                if match and match.group(3) is None:
                    start = float(match.group(1))
                elif match:
                    end, ticks = float(match.group(1)), int(match.group(3))
    except OSError as error:
        raise BenchError(f'cannot read {log_path}: {error}') from None
    if start is None or end is None or not end > start:
        raise BenchError(f'{log_path}: no first tick and end_time of the simulator in the log')
    return end - start, ticks


def lockstep_rtf(duration: float, work: str, timeout: float, compose: bool = False) -> dict:
    """The real-time factor while the graph ticks: from the simulator's first tick to its end_time,
    by the stamps of its own log lines, so that start-up and shutdown are left out.

    compose: the graph as one process (`run --compose`); its keys are then composed_lockstep_*.
    The live view is off in both, so that the graph alone is timed.
    """
    from emobot_bringup.domains import DomainLease
    key = 'composed_lockstep' if compose else 'lockstep'
    run_dir = os.path.join(work, key)
    with DomainLease() as domain_id:
        wall = _run_graph(['--speed', 'max', '--no-record', '--no-foxglove'] +
                          (['--compose'] * compose), duration, domain_id, run_dir, timeout)
    # "starting" comes with the tick of t = 0, "end_time" with the one of t = D.
    ticking, _ = ticking_time(
        os.path.join(run_dir, 'logs', 'compose.log' if compose else 'sim.log'))
    return {f'{key}_rtf': round(duration / ticking, 1),
            f'{key}_rtf_incl_startup': round(duration / wall, 1),
            f'{key}_startup_s': round(wall - ticking, 2)}


def floor_ratios(results: dict, sensor_rate: float = 20.0) -> dict:
    """Each lockstep graph's wall time a tick, and that as a multiple of the ping-pong floor
    of a tick."""
    out = {}
    rtt = (results.get('pingpong_rtt_ms') or {}).get('p50')
    floor = HOPS_PER_TICK / 2.0 * rtt if rtt else None
    if floor:
        out['pingpong_floor_tick_ms'] = round(floor, 3)
    for key in ('lockstep', 'composed_lockstep'):
        rtf = results.get(f'{key}_rtf')
        if rtf:
            tick_ms = 1000.0 / (rtf * sensor_rate)
            out[f'{key}_tick_ms'] = round(tick_ms, 3)
            if floor:
                out[f'{key}_tick_over_floor'] = round(tick_ms / floor, 1)
    return out


def recorder(duration: float, work: str, timeout: float) -> dict:
    from emobot_bringup.domains import DomainLease
    bag = os.path.join(work, 'recorder', 'bag')
    with DomainLease() as domain_id:
        wall = _run_graph(['--speed', 'max', '--bag', bag], duration, domain_id,
                          os.path.join(work, 'recorder'), timeout)
    path = os.path.join(bag, 'recorder_tally.json')
    try:
        with open(path) as handle:
            tally = json.load(handle)
        totals = tally['totals']
        written, dropped = int(totals['written']), int(totals['dropped'])
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise BenchError(f'{path}: no usable recorder tally ({error})') from None
    return {'recorder_msgs_per_s': round(written / wall, 1),
            'recorder_msgs_per_sim_s': round(written / duration, 1), 'recorder_dropped': dropped,
            'recorder_written': written, 'recorder_run_wall_s': round(wall, 2),
            'recorder_closed': bool(tally.get('closed'))}


def realtime_latency(duration: float, work: str, timeout: float,
                     threshold_ms: float = 5.0) -> dict:
    """Latency at real time over the run, and what its stalls were (emobot_experiments.stalls):
    while the run lasts, a thread samples the scheduler's accounting of every process started here
    (the graph, the probe)."""
    from emobot_bringup.domains import DomainLease
    from emobot_experiments import stalls
    load_at_start = os.getloadavg()[0]
    with DomainLease() as domain_id:
        env = _graph_env(domain_id)
        # The probe listens from the first frame for a little less than the run ticks.
        probe = subprocess.Popen([_executable('bench_latency_probe'), '--ros-args',
                                  '-p', f'duration:={max(duration - 1.0, 1.0)}',
                                  '-p', f'timeout:={timeout}'],
                                 env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True)
        try:
            with stalls.ProcSampler(os.getpid()) as sampler:
                _run_graph(['--speed', '1', '--no-record'], duration, domain_id,
                           os.path.join(work, 'realtime'), timeout)
                out, err = probe.communicate(timeout=30.0)
        finally:
            if probe.poll() is None:
                probe.kill()
                probe.wait()
    result = _json_line(out, 'bench_latency_probe')
    latency = np.array(result['latency_ms'])
    if latency.size == 0:
        raise BenchError(
            'the latency probe saw no cmd_vel answering a sensor tick (is cmd_vel stamped?)')
    path = {pid for pid, name in sampler.names.items() if name in stalls.TICK_PATH}
    spans = stalls.intervals(sampler.samples, path)
    found = stalls.attribute_stalls(result['sensed_s'], latency,
                                    [(g[0], g[1]) for g in result['gc']],
                                    [(t0, t1, wait) for t0, t1, wait, *_ in spans], threshold_ms)
    origin = result['sensed_s'][0]
    found['worst'] = [stalls.describe(s, spans, sampler.names, origin) for s in found['worst']]
    busy = [s[4] for s in spans if s[4] is not None]
    return {'realtime_latency_p50_ms': round(float(np.percentile(latency, 50)), 3),
            'realtime_latency_p99_ms': round(float(np.percentile(latency, 99)), 3),
            'realtime_latency_max_ms': round(float(latency.max()), 3),
            'realtime_ticks': int(result['frames']),
            'realtime_latency_samples': int(latency.size),
            'realtime_unanswered_ticks': int(result['unanswered']),
            'realtime_stalls': found,
            'realtime_probe_gc': {
                'collections': result['gc_counts'],
                'listed_ms': round(sum(g[1] - g[0] for g in result['gc']) * 1000.0, 3)},
            'realtime_machine': {
                'load_average_1m_at_start': round(load_at_start, 2),
                'load_average_1m_at_end': round(os.getloadavg()[0], 2),
                'busy_share': round(float(np.mean(busy)), 3) if busy else None,
                'sampled_processes': sorted(set(sampler.names.values())),
                'samples': len(sampler.samples), 'sampler_cpu_s': round(sampler.cpu_s, 2)}}


def goals(results: dict) -> dict:
    out = {}
    for key, (op, target) in GOALS.items():
        value = results.get(key)
        met = None if value is None else (value >= target if op == '>=' else value <= target)
        out[key] = {'goal': f'{op} {target:g}', 'value': value, 'met': met}
    return out


def build_parser():
    parser = argparse.ArgumentParser(prog='bench', description=__doc__.splitlines()[0])
    parser.add_argument('--json', default=None, help='write the results to this file as well')
    parser.add_argument('--headless-duration', type=float, default=300.0,
                        help='simulated s (default 300)')
    parser.add_argument('--graph-duration', type=float, default=60.0,
                        help='simulated s of each lockstep run (default 60)')
    parser.add_argument('--realtime-duration', type=float, default=60.0,
                        help='seconds of the real-time latency run (default 60)')
    parser.add_argument('--pings', type=int, default=500,
                        help='ping-pong round trips (default 500)')
    parser.add_argument('--skip-graph', action='store_true',
                        help='only the in-process measurements')
    parser.add_argument(
        '--only', default=None,
        help=f'comma-separated parts to measure, of: {",".join(PARTS)} (default: all)')
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    for name in ('headless_duration', 'graph_duration', 'realtime_duration'):
        if not getattr(args, name) > 0:
            print(f'bench: --{name.replace("_", "-")} must be > 0', file=sys.stderr)
            return 2
    chosen = (set(PARTS) if args.only is None
              else {p.strip() for p in args.only.split(',') if p.strip()})
    if chosen - set(PARTS) or not chosen:
        print(f'bench: --only takes parts of {",".join(PARTS)}, not {args.only!r}',
              file=sys.stderr)
        return 2
    if args.skip_graph:
        chosen -= set(GRAPH_PARTS)
    results, errors = {}, {}
    load_at_start = round(os.getloadavg()[0], 2)    # other work on the machine slows every number

    def part(which, name, func, *func_args):
        if which not in chosen:
            return
        print(f'bench: {name} ...', file=sys.stderr, flush=True)
        try:
            value = func(*func_args)
        except (BenchError, ImportError, OSError, ValueError) as error:
            errors[name] = str(error)
            print(f'bench: {name} failed: {error}', file=sys.stderr, flush=True)
            return
        if isinstance(value, dict) and name not in ('headless_profile', 'headless_stage_us',
                                                    'pingpong_rtt_ms'):
            results.update(value)
        else:
            results[name] = round(value, 1) if isinstance(value, float) else value

    part('headless', 'headless_rtf', headless_rtf, args.headless_duration)
    part('physics', 'physics_only_rtf', physics_only_rtf, args.headless_duration)
    part('simulator', 'simulator_rtf', simulator_rtf, args.headless_duration)
    part('profile', 'headless_profile', headless_profile, min(args.headless_duration, 60.0))
    part('profile', 'headless_stage_us', headless_stages, min(args.headless_duration, 60.0))
    part('sweep', 'sweep_seeds_per_minute', sweep_seeds_per_minute, args.headless_duration)
    if chosen & set(GRAPH_PARTS):
        timeout = 120.0 + 20.0 * args.graph_duration
        with tempfile.TemporaryDirectory(prefix='emobot-bench-') as work:
            # The ping-pong floor between the two lockstep graphs: all three see the same machine.
            part('lockstep', 'lockstep_rtf', lockstep_rtf, args.graph_duration, work, timeout)
            part('pingpong', 'pingpong_rtt_ms', pingpong_rtt_ms, args.pings)
            part('composed_lockstep', 'composed_lockstep_rtf', lockstep_rtf, args.graph_duration,
                 work, timeout, True)
            results.update(floor_ratios(results))
            part('realtime', 'realtime_latency', realtime_latency, args.realtime_duration, work,
                 args.realtime_duration + 120.0)
            part('recorder', 'recorder', recorder, args.graph_duration, work, timeout)
    machine = machine_info()
    machine['load_average_1m_at_start'] = load_at_start
    machine['load_average_1m_at_end'] = round(os.getloadavg()[0], 2)
    document = {'machine': machine, 'results': results, 'goals': goals(results), 'errors': errors,
                'settings': {'headless_duration_s': args.headless_duration,
                             'graph_duration_s': args.graph_duration,
                             'realtime_duration_s': args.realtime_duration, 'pings': args.pings,
                             'parts': [p for p in PARTS if p in chosen]}}
    for key, goal in document['goals'].items():
        verdict = {True: 'met', False: 'missed', None: 'not measured'}[goal['met']]
        print(f'bench: goal {key} {goal["goal"]}: {goal["value"]} ({verdict})', file=sys.stderr)
    text = json.dumps(document, indent=2)
    print(text)
    if args.json:
        write_json_atomic(args.json, document, indent=2)
    return 1 if errors else 0


if __name__ == '__main__':
    sys.exit(main())
