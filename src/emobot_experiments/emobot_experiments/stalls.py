"""What a stall of the real-time graph was: the evidence (/proc, the probe's collections)
and the rule.

`ProcSampler` samples, from outside, the scheduler's accounting of every thread of a process
tree (/proc/<pid>/task/<tid>/schedstat: time on a CPU and time waiting on a run queue, in ns)
and the machine's CPU time (/proc/stat), every `period` s, on CLOCK_MONOTONIC. `intervals`
turns the samples into the run-queue wait of the tree per sampling interval, and
`attribute_stalls` (pure) says for each tick above a threshold which cause the evidence
supports:

- excess = the tick's latency - the run's median latency (the normal answer time);
- gc_ms = how much of the tick's interval [frame arrival, cmd_vel arrival] the probe spent in
  its own garbage collections;
- sched_ms = the run-queue wait of the threads of the processes a tick passes through (TICK_PATH)
  in the sampling intervals that overlap the tick's interval, less what they wait in as much
  time at the run's median rate;
- the cause is the larger of gc_ms and sched_ms if it is at least half the excess, else
  'unknown' (a stall in a node's own Python, its garbage collector, DDS, or a sampling gap).
"""
import os
import threading
import time

import numpy as np

CAUSES = ('gc', 'scheduling', 'unknown')
TICK_PATH = ('bench_latency_p', 'sim_node', 'virtual_sensors', 'ivs_node', 'selector_node',
             'behaviour_node')
"""The processes a tick passes through (their /proc names, cut to 15 characters): the probe and
the five nodes. Only their wait counts towards sched_ms; the others' (the runner, foxglove) is
listed beside a stall."""
WORST_KEPT = 10


def descendants(root: int) -> dict:
    """{pid: name} of every process below `root` (not `root` itself), from /proc/*/stat."""
    parents, names = {}, {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat') as stream:
                stat = stream.read()
        except OSError:
            continue
        close = stat.rfind(')')
        parents[int(entry)] = int(stat[close + 2:].split()[1])
        names[int(entry)] = stat[stat.find('(') + 1:close]
    found, todo = {}, [root]
    while todo:
        parent = todo.pop()
        for pid, ppid in parents.items():
            if ppid == parent and pid not in found:
                found[pid] = names[pid]
                todo.append(pid)
    return found


def machine_cpu(fd: int):
    """(busy, total) jiffies of all CPUs from /proc/stat (opened as `fd`)."""
    fields = [int(v) for v in os.pread(fd, 512, 0).split(b'\n', 1)[0].split()[1:]]
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)
    return sum(fields) - idle, sum(fields)


class ProcSampler:
    """A thread sampling the scheduler's accounting of the process tree below `root`
    (and `extra` pids).

    Every `rescan` s it looks for the tree's processes and their threads and opens each thread's
    schedstat; every `period` s it reads them again through the open files (pread), which costs
    about a microsecond a thread instead of the tens an open and a read take."""

    def __init__(self, root: int, extra=(), period: float = 0.02, rescan: float = 1.0):
        self.root, self.extra, self.period, self.rescan = root, dict(extra), period, rescan
        self.samples, self.names, self.cpu_s = [], {}, 0.0
        self._files, self._last = {}, {}    # (pid, tid) -> fd, its last (cpu, wait) ns
        self._ended = {}                    # pid -> (cpu, wait) ns of its threads that have ended
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name='proc-sampler', daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()

    def _open_threads(self, pids):
        for pid in pids:
            try:
                tids = os.listdir(f'/proc/{pid}/task')
            except OSError:
                continue
            for tid in tids:
                if (pid, tid) not in self._files:
                    try:
                        self._files[(pid, tid)] = os.open(f'/proc/{pid}/task/{tid}/schedstat',
                                                          os.O_RDONLY)
                    except OSError:
                        pass

    def _read(self) -> dict:
        """{pid: (cpu, wait) ns} summed over its threads; an ended thread's last reading
        stays in the sum."""
        stats, gone = dict(self._ended), []
        for key, fd in self._files.items():
            try:
                fields = os.pread(fd, 128, 0).split()
            except OSError:
                fields = None
            if not fields:          # the thread has ended
                gone.append(key)
                continue
            self._last[key] = reading = (int(fields[0]), int(fields[1]))
            cpu, wait = stats.get(key[0], (0, 0))
            stats[key[0]] = (cpu + reading[0], wait + reading[1])
        for key in gone:
            os.close(self._files.pop(key))
            last = self._last.pop(key, (0, 0))
            cpu, wait = self._ended.get(key[0], (0, 0))
            self._ended[key[0]] = (cpu + last[0], wait + last[1])
            cpu, wait = stats.get(key[0], (0, 0))
            stats[key[0]] = (cpu + last[0], wait + last[1])
        return stats

    def _run(self):
        me, scanned = os.getpid(), -1e9
        machine = os.open('/proc/stat', os.O_RDONLY)
        try:
            while not self._stop.is_set():
                now = time.monotonic()
                if now - scanned >= self.rescan:
                    pids = {pid: name for pid, name in descendants(self.root).items() if pid != me}
                    pids.update(self.extra)
                    self.names.update(pids)
                    self._open_threads(pids)
                    scanned = now
                stats = self._read()
                self.samples.append((time.monotonic(), stats, machine_cpu(machine)))
                self.cpu_s = time.thread_time()         # what the sampling itself costs
                self._stop.wait(self.period)
        finally:
            os.close(machine)
            for fd in self._files.values():
                os.close(fd)
            self._files.clear()


def intervals(samples, path=None) -> list:
    """[(t0, t1, wait_ms, cpu_ms, machine_busy, {pid: wait_ms})] between consecutive samples, over
    the processes present in both; wait_ms and cpu_ms are summed over the pids in `path` (all if
    None), the dict has every process; machine_busy is the share of all CPUs' time not idle."""
    out = []
    for (t0, s0, m0), (t1, s1, m1) in zip(samples, samples[1:]):
        waits = {pid: (s1[pid][1] - s0[pid][1]) / 1e6 for pid in s1 if pid in s0}
        on_path = [pid for pid in waits if path is None or pid in path]
        cpu = sum((s1[pid][0] - s0[pid][0]) / 1e6 for pid in on_path)
        total = m1[1] - m0[1]
        busy = (m1[0] - m0[0]) / total if total > 0 else None
        out.append((t0, t1, sum(waits[pid] for pid in on_path), cpu, busy, waits))
    return out


def _overlap(a0, a1, b0, b1) -> float:
    return max(0.0, min(a1, b1) - max(a0, b0))


def attribute_stalls(sensed_s, latency_ms, gc_spans, waits, threshold_ms: float = 5.0) -> dict:
    """The stalls (ticks above threshold_ms) and their causes by the rule of the
    module's docstring.

    sensed_s, latency_ms: per answered tick, the frame's arrival (s) and its latency (ms);
    gc_spans: [(start_s, end_s), ...] of the probe's collections; waits: [(t0, t1, wait_ms), ...]
    of the graph's run-queue wait per sampling interval. All times on one clock.
    """
    latency = np.asarray(latency_ms, dtype=float)
    counts = dict.fromkeys(CAUSES, 0)
    result = {'threshold_ms': threshold_ms, 'count': 0, 'by_cause': counts,
              'baseline_ms': round(float(np.median(latency)), 3) if latency.size else None,
              'worst': []}
    if not latency.size:
        return result
    baseline = float(np.median(latency))
    rates = [w / (t1 - t0) for t0, t1, w in waits if t1 > t0]
    rate = float(np.median(rates)) if rates else 0.0            # ms of wait per s
    stalls = []
    for start, ms in zip(sensed_s, latency):
        if ms <= threshold_ms:
            continue
        end = start + ms / 1000.0
        excess = ms - baseline
        gc_ms = sum(_overlap(start, end, g0, g1) for g0, g1 in gc_spans) * 1000.0
        covering = [(t0, t1, w) for t0, t1, w in waits if _overlap(start, end, t0, t1) > 0]
        if covering:
            span = max(t1 for _, t1, _ in covering) - min(t0 for t0, _, _ in covering)
            sched_ms = max(0.0, sum(w for _, _, w in covering) - rate * span)
        else:
            sched_ms = 0.0
        cause = 'unknown'
        best, value = max((('gc', gc_ms), ('scheduling', sched_ms)), key=lambda kv: kv[1])
        if value >= 0.5 * excess:
            cause = best
        counts[cause] += 1
        stalls.append({'at_s': start, 'latency_ms': round(float(ms), 3), 'cause': cause,
                       'gc_ms': round(gc_ms, 3), 'sched_wait_ms': round(sched_ms, 3),
                       'sampled': bool(covering)})
    result['count'] = len(stalls)
    result['worst'] = sorted(stalls, key=lambda s: -s['latency_ms'])[:WORST_KEPT]
    return result


def describe(stall: dict, spans, names: dict, origin: float) -> dict:
    """A stall of attribute_stalls with the evidence beside it: its time from `origin`, the
    run-queue wait (ms) of each process and the machine's busy share over the sampling
    intervals that overlap it.
    spans: the output of `intervals`; names: {pid: process name}."""
    start = stall['at_s']
    end = start + stall['latency_ms'] / 1000.0
    covering = [s for s in spans if _overlap(start, end, s[0], s[1]) > 0]
    waits = {}
    for _, _, _, _, _, per_pid in covering:
        for pid, ms in per_pid.items():
            key = f'{names.get(pid, "?")}[{pid}]'
            waits[key] = waits.get(key, 0.0) + ms
    busy = [s[4] for s in covering if s[4] is not None]
    out = dict(stall, at_s=round(start - origin, 3))
    out['wait_ms_by_process'] = {k: round(v, 2)
                                 for k, v in sorted(waits.items(), key=lambda kv: -kv[1])
                                 if v > 0.05}
    out['machine_busy'] = round(float(np.mean(busy)), 2) if busy else None
    return out
