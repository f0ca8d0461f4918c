"""What every experiment shares: parameters, parallel tasks, a progress bar, JSON output.

An experiment is a module with
  NAME, DESCRIPTION,
  PARAMS      dict name -> default (int, float, str or a list of floats); ``--set`` overrides,
  tasks(params, seeds) -> list of picklable task descriptions (one per seed, or per grid cell),
  run_task(task) -> picklable result (a plain function: it runs in a worker process),
  summarise(params, seeds, results) -> the JSON-ready dict of results,
  figures(params, summary, results, out_dir) -> list of the PNG paths written.
The tasks of one run go to an executor: the local multiprocessing pool (one process per
core by default) or, with ``--ray``, Ray tasks on a cluster (RayExecutor). Seeds are
independent and every task seeds itself, so the executor changes the wall time and
nothing else. ``--sweep KEY=V1,V2`` runs the experiment at every point of a grid over
its parameters, all points' tasks in one batch, and summarises each point on its own.
"""
import itertools
import multiprocessing
import os
import platform
import re
import socket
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
            raise ExperimentError(
                f"unknown parameter '{key}' (known: {', '.join(sorted(defaults))})")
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
            raise ExperimentError(
                f"parameter '{key}': cannot read '{text}' as {type(default).__name__}") from None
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


class PoolExecutor:
    """The local process pool (fork): ``jobs`` worker processes, or this process alone for one job.

    An executor is a context manager with ``map(func, tasks, progress)``, the results of
    ``func`` over ``tasks`` in task order, and ``describe()``, a JSON-ready note of where
    the tasks ran. ``func`` must be a module-level function (it is sent by name).
    """

    def __init__(self, jobs: int):
        self.jobs = max(int(jobs), 1)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def describe(self) -> dict:
        return {'kind': 'pool', 'jobs': self.jobs}

    def map(self, func, tasks, progress: Progress):
        results = [None] * len(tasks)
        if self.jobs <= 1 or len(tasks) <= 1:
            for index, task in enumerate(tasks):
                results[index] = func(task)
                progress.advance()
            return results
        with multiprocessing.get_context('fork').Pool(
                processes=min(self.jobs, len(tasks))) as pool:
            for index, result in pool.imap_unordered(
                    _indexed, [(func, i, t) for i, t in enumerate(tasks)]):
                results[index] = result
                progress.advance()
        return results


class RayExecutor:
    """Each task a Ray task (one CPU) on a Ray cluster.

    ``address`` is ``local`` (start a Ray instance in this process with ``num_cpus``
    CPUs, stopped again on exit; its workers get this process's sys.path), ``auto``
    (the cluster this machine has joined, or RAY_ADDRESS) or ``HOST:PORT`` of a
    cluster's head (``ray://HOST:10001`` for Ray Client). If this process is connected to
    Ray already, that connection is used and left open. Ray is imported only here: it is
    heavy, and the pool does not need it.
    The workers import the experiment's modules by name, so every node of the cluster
    needs the same checkout built (README: experiments on a Ray cluster).
    """

    def __init__(self, address: str, num_cpus=None):
        self.address, self.num_cpus = address, num_cpus
        self._ray, self._owned = None, False

    def __enter__(self):
        try:
            import ray
        except ImportError as error:
            raise ExperimentError(
                f'--ray needs the package ray (requirements.txt): {error}') from None
        self._ray = ray
        if not ray.is_initialized():
            try:
                if self.address == 'local':
                    # The workers import from where this process imports (installed, or src/).
                    path = os.pathsep.join(entry for entry in sys.path
                                           if entry and os.path.isdir(entry))
                    ray.init(num_cpus=self.num_cpus, include_dashboard=False, log_to_driver=False,
                             runtime_env={'env_vars': {'PYTHONPATH': path}})
                else:
                    _reachable(self.address)
                    ray.init(address=self.address, log_to_driver=False)
            except (ConnectionError, RuntimeError, ValueError) as error:
                raise ExperimentError(
                    f'cannot join the Ray cluster at {self.address!r}: {error}') from None
            self._owned = True
        return self

    def __exit__(self, *exc):
        if self._owned:
            self._ray.shutdown()
            self._owned = False
        return False

    def describe(self) -> dict:
        cpus = (self._ray.cluster_resources().get('CPU')
                if self._ray and self._ray.is_initialized() else None)
        return {'kind': 'ray', 'address': self.address,
                'cpus': None if cpus is None else int(cpus)}

    def map(self, func, tasks, progress: Progress):
        ray = self._ray
        remote = ray.remote(num_cpus=1)(_apply)
        index_of = {remote.remote(func, task): index for index, task in enumerate(tasks)}
        results, pending = [None] * len(tasks), list(index_of)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    results[index_of[ref]] = ray.get(ref)
                    progress.advance()
        except ray.exceptions.RayError as error:
            for ref in pending:
                ray.cancel(ref, force=True)
            cause = getattr(error, 'cause', None)
            if isinstance(cause, ImportError) or 'No module named' in str(error):
                raise ExperimentError(
                    'the Ray workers cannot import the experiment: start every node of the '
                    'cluster with `scripts/emobot ray start` from the same checkout, built '
                    f'({_last_line(error, "No module named")})') from None
            if isinstance(cause, Exception):    # the task's own error, as the pool raises it
                raise cause from None
            raise ExperimentError(f'a Ray task failed: {_last_line(error, "Error")}') from None
        return results


def _last_line(error, word: str) -> str:
    """The last line of a Ray error (its text holds the remote traceback) that has `word`,
    else its last."""
    lines = [line.strip() for line in str(error).splitlines() if line.strip() not in ('', ')')]
    return next((line for line in reversed(lines) if word in line),
                lines[-1] if lines else type(error).__name__)


def _reachable(address: str, timeout: float = 10.0):
    """Refuse a HOST:PORT (or ray://HOST:PORT) that takes no connection: Ray itself would
    retry for minutes."""
    if address == 'auto':
        return
    host, sep, port = address.split('://', 1)[-1].rpartition(':')
    if not sep or not port.isdigit():
        raise ExperimentError(f"--ray expects HOST:PORT, 'auto' or 'local', got {address!r}")
    try:
        socket.create_connection((host.strip('[]'), int(port)), timeout=timeout).close()
    except OSError as error:
        raise ConnectionError(f'nothing answers at {host}:{port} ({error})') from None


def make_executor(ray_address, jobs: int):
    """The pool, or Ray when ``ray_address`` is given (``--jobs`` is then the CPUs of a
    ``local`` instance)."""
    if ray_address:
        return RayExecutor(ray_address, num_cpus=max(int(jobs), 1))
    return PoolExecutor(jobs)


def run_tasks(func, tasks, jobs: int, progress: Progress):
    """Results of ``func`` over ``tasks`` in task order, computed by ``jobs`` processes."""
    return PoolExecutor(jobs).map(func, tasks, progress)


def _apply(func, task):
    return func(task)


def _indexed(item):
    func, index, task = item
    return index, func(task)


def parse_sweep(defaults: dict, pairs) -> list:
    """``[(key, [values])]`` from ``KEY=V1,V2,...`` strings, each value typed like the default.

    The values are separated by commas, or by semicolons when the text holds one (a
    list-valued parameter, or a string with commas of its own: ``p_values=0,0.1;0.2,0.5``).
    """
    axes, seen = [], set()
    for pair in pairs or ():
        key, sep, text = pair.partition('=')
        if not sep:
            raise ExperimentError(f"--sweep expects key=v1,v2,..., got '{pair}'")
        if key in seen:
            raise ExperimentError(f"--sweep: '{key}' is given twice")
        seen.add(key)
        items = [item.strip() for item in text.split(';' if ';' in text else ',')]
        if not items or any(not item for item in items):
            raise ExperimentError(f"--sweep {key}: an empty value in '{text}'")
        values = [parse_overrides(defaults, [f'{key}={item}'])[key] for item in items]
        if any(values.count(value) > 1 for value in values):
            raise ExperimentError(f"--sweep {key}: a value is repeated in '{text}'")
        axes.append((key, values))
    return axes


def sweep_points(axes) -> list:
    """Every point of the grid, as {key: value}, the last key varying fastest."""
    keys = [key for key, _ in axes]
    return [dict(zip(keys, values))
            for values in itertools.product(*(values for _, values in axes))]


def point_label(point: dict) -> str:
    """A directory name for a grid point, e.g. ``duration=60,world=open_room``."""
    text = ','.join(f"{key}={';'.join(map(str, v)) if isinstance(v, list) else v}"
                    for key, v in point.items())
    return re.sub(r'[^A-Za-z0-9._=,;+-]', '_', text)


def policy_names(text: str, allowed) -> list:
    """The policies of a comma-separated `policies` parameter; ExperimentError unless a
    non-empty subset of allowed."""
    names = [name.strip() for name in text.split(',') if name.strip()]
    if not names or any(name not in allowed for name in names):
        raise ExperimentError(
            f'policies must be a comma-separated subset of {list(allowed)}, got {text!r}')
    return names


def spread(values) -> dict:
    """Mean, sample standard deviation (0 for one value), min and max of per-seed values,
    rounded to 4 places."""
    import numpy as np

    values = np.asarray(values, dtype=float)
    return {'mean': round(float(values.mean()), 4),
            'std': round(float(values.std(ddof=1)) if len(values) > 1 else 0.0, 4),
            'min': round(float(values.min()), 4), 'max': round(float(values.max()), 4)}


def plot_policies(axes, metrics, summary: dict, results: list):
    """One panel per metric: each policy's mean ± std over seeds as a bar, its seeds as dots (the
    `policies` of a summary, the per-seed `whole` of the results)."""
    import matplotlib.pyplot as plt
    import numpy as np

    names = list(summary['policies'])
    for ax, metric in zip(axes, metrics):
        for i, name in enumerate(names):
            values = [r['whole'][metric] for r in results if r['policy'] == name]
            ax.scatter(np.full(len(values), i) + np.linspace(-0.15, 0.15, len(values)), values,
                       s=10, color='gray', zorder=3)
            entry = summary['policies'][name][metric]
            ax.bar(i, entry['mean'], yerr=entry['std'], color=plt.get_cmap('tab10')(i), alpha=0.7,
                   capsize=4)
        ax.set_xticks(range(len(names)), names, rotation=30, ha='right', fontsize=8)
        ax.set_title(metric, fontsize=9)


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
                   progress_enabled=None, sweep=None, executor=None) -> dict:
    """Run one experiment end to end; returns the JSON document it wrote.

    ``sweep`` is parse_sweep's grid: the document then holds ``sweep`` and one entry in
    ``points`` per grid point (its parameters, the experiment's summary and figures, which
    go to OUT/POINT_LABEL/). ``executor`` defaults to the pool of ``jobs`` processes.
    """
    if seeds < 1:
        raise ExperimentError('--seeds must be at least 1')
    points = sweep_points(sweep) if sweep else [{}]
    cells, tasks = [], []
    for point in points:
        point_params = dict(params, **point)
        point_tasks = module.tasks(point_params, seeds)
        cells.append((point, point_params, len(tasks), len(point_tasks)))
        tasks.extend(point_tasks)
    progress = Progress(len(tasks), module.NAME, enabled=progress_enabled)
    executor = executor or PoolExecutor(jobs)
    start = time.monotonic()
    with executor:
        results = executor.map(module.run_task, tasks, progress)
        where = executor.describe()
    wall = time.monotonic() - start
    json_dir = os.path.dirname(os.path.abspath(json_path))
    entries, labels = [], set()
    for point, point_params, first, count in cells:
        point_results = results[first:first + count]
        summary = module.summarise(point_params, seeds, point_results)
        point_dir = out_dir
        if sweep:
            label = point_label(point)
            label = label if label not in labels else f'{label},{len(labels)}'
            labels.add(label)
            point_dir = os.path.join(out_dir, label)
        figures = module.figures(point_params, summary, point_results, point_dir)
        relative = [os.path.relpath(path, json_dir) for path in figures]
        entries.append({'point': point, **summary, 'figures': relative} if sweep else
                       {**summary, 'figures': relative})
    document = {
        'experiment': module.NAME,
        'params': params,
        **({'sweep': {key: values for key, values in sweep}} if sweep else {}),
        'seeds': seeds,
        'jobs': jobs,
        'executor': where,
        'wall_seconds': round(wall, 3),
        'machine': machine_info(),
        **({'points': entries} if sweep else entries[0]),
    }
    files.write_json_atomic(json_path, document, indent=2)
    return document
