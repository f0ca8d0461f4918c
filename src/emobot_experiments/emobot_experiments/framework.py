"""What every experiment shares: parameters, parallel tasks, a progress bar, JSON output.

An experiment is a module with
  NAME, DESCRIPTION,
  PARAMS      dict name -> default (int, float, str or a list of floats); ``--set`` overrides,
  tasks(params, seeds) -> list of picklable task descriptions (one per seed, or per grid cell),
  run_task(task) -> picklable result (a plain function: it runs in a worker process),
  summarise(params, seeds, results) -> the JSON-ready dict of results,
  figures(params, summary, results, out_dir) -> list of the PNG paths written.
The tasks of one run go to a multiprocessing pool (one process per core by default):
seeds are independent, so the pool changes the wall time and nothing else.
"""
import multiprocessing
import os
import platform
import sys
import time

from emobot_common import files


class ExperimentError(ValueError):
    """A bad parameter or input; the CLI prints it on one line and exits 1."""


def parse_overrides(defaults: dict, pairs) -> dict:
    """Apply ``key=value`` strings to a copy of ``defaults``, typed like the default."""
    params = dict(defaults)
    for pair in pairs or ():
        key, sep, text = pair.partition('=')
        if not sep:
            raise ExperimentError(f"--set expects key=value, got '{pair}'")
        if key not in defaults:
            raise ExperimentError(f"unknown parameter '{key}' (known: {', '.join(sorted(defaults))})")
        default = defaults[key]
        try:
            if isinstance(default, bool):
                if text.lower() not in ('true', 'false', '1', '0'):
                    raise ValueError(text)
                value = text.lower() in ('true', '1')
            elif isinstance(default, int):
                value = int(text)
            elif isinstance(default, float):
                value = float(text)
            elif isinstance(default, (list, tuple)):
                value = [float(item) for item in text.split(',') if item.strip()]
            else:
                value = text
        except ValueError:
            raise ExperimentError(f"parameter '{key}': cannot read '{text}' as {type(default).__name__}") from None
        if isinstance(value, float) and value != value:
            raise ExperimentError(f"parameter '{key}': NaN is not a value")
        params[key] = value
    return params


class Progress:
    """A one-line progress bar on stderr (only when stderr is a terminal, or when forced)."""

    def __init__(self, total: int, label: str, stream=None, enabled=None, width: int = 30):
        self.total, self.label, self.width = max(total, 1), label, width
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.done = 0
        self.start = time.monotonic()

    def advance(self, n: int = 1):
        self.done += n
        if not self.enabled:
            return
        frac = min(self.done / self.total, 1.0)
        elapsed = time.monotonic() - self.start
        eta = elapsed / frac - elapsed if frac > 0 else float('nan')
        bar = '#' * int(frac * self.width)
        self.stream.write(f'\r{self.label} [{bar:<{self.width}}] {self.done}/{self.total}'
                          f' {elapsed:6.1f}s eta {eta:6.1f}s')
        if self.done >= self.total:
            self.stream.write('\n')
        self.stream.flush()


def run_tasks(func, tasks, jobs: int, progress: Progress):
    """Results of ``func`` over ``tasks`` in task order, computed by ``jobs`` processes."""
    results = [None] * len(tasks)
    if jobs <= 1 or len(tasks) <= 1:
        for index, task in enumerate(tasks):
            results[index] = func(task)
            progress.advance()
        return results
    with multiprocessing.get_context('fork').Pool(processes=min(jobs, len(tasks))) as pool:
        for index, result in pool.imap_unordered(_indexed, [(func, i, t) for i, t in enumerate(tasks)]):
            results[index] = result
            progress.advance()
    return results


def _indexed(item):
    func, index, task = item
    return index, func(task)


def save_figure(fig, path: str) -> str:
    """Save a matplotlib figure atomically and close it."""
    import matplotlib.pyplot as plt
    try:
        with files.replacing(path) as tmp:
            fig.savefig(tmp, dpi=110, bbox_inches='tight')
    finally:
        plt.close(fig)
    return path


def machine_info() -> dict:
    model = ''
    try:
        with open('/proc/cpuinfo') as info:
            for line in info:
                if line.startswith('model name'):
                    model = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    return {'cpu': model or platform.processor(), 'cores': os.cpu_count(),
            'load_average_1m': round(os.getloadavg()[0], 2),
            'python': platform.python_version(), 'system': platform.platform()}


def run_experiment(module, params: dict, seeds: int, jobs: int, out_dir: str, json_path: str,
                   progress_enabled=None) -> dict:
    """Run one experiment end to end; returns the JSON document it wrote."""
    if seeds < 1:
        raise ExperimentError('--seeds must be at least 1')
    tasks = module.tasks(params, seeds)
    progress = Progress(len(tasks), module.NAME, enabled=progress_enabled)
    start = time.monotonic()
    results = run_tasks(module.run_task, tasks, jobs, progress)
    wall = time.monotonic() - start
    summary = module.summarise(params, seeds, results)
    figures = module.figures(params, summary, results, out_dir)
    document = {
        'experiment': module.NAME,
        'params': params,
        'seeds': seeds,
        'jobs': jobs,
        'wall_seconds': round(wall, 3),
        'machine': machine_info(),
        **summary,
        'figures': [os.path.relpath(path, os.path.dirname(os.path.abspath(json_path))) for path in figures],
    }
    files.write_json_atomic(json_path, document, indent=2)
    return document
