"""Experiments over a parameter grid (--sweep) and as Ray tasks (--ray): the local pool's numbers.

The Ray tests start a local Ray instance of 2 CPUs in a temporary directory of its own
(RAY_TMPDIR) and check that none of its processes outlives the run.
"""
import json
import math
import os
import shutil
import signal
import tempfile
import time

import pytest
import ray

from emobot_experiments import bench
from emobot_experiments.experiment import main as experiment_main
from emobot_experiments.framework import ExperimentError, Progress, RayExecutor

WHERE_AND_HOW_FAST = ('executor', 'wall_seconds', 'machine')    # not what was computed


def _run(out, name, *args):
    assert experiment_main([name, '--out', str(out), '--no-progress', *args]) == 0
    return json.loads((out / f'{name}.json').read_text())


def _numbers(document):
    return {key: value for key, value in document.items() if key not in WHERE_AND_HOW_FAST}


def _names(pid: str, marker: str) -> bool:
    """Whether the process's command line, environment or an open file names `marker`."""
    for name in ('cmdline', 'environ'):
        with open(f'/proc/{pid}/{name}', 'rb') as handle:
            if marker.encode() in handle.read():
                return True
    for fd in os.listdir(f'/proc/{pid}/fd'):
        try:
            if marker in os.readlink(f'/proc/{pid}/fd/{fd}'):
                return True
        except OSError:
            continue
    return False


def _processes_of(marker: str) -> list:
    """Live processes (not this one or zombies) naming `marker` (Ray's renamed `ray::` too)."""
    pids = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            with open(f'/proc/{entry}/stat') as stat:
                if stat.read().rpartition(')')[2].split()[0] == 'Z':
                    continue
            if _names(entry, marker):
                pids.append(int(entry))
        except OSError:                                   # gone meanwhile, or not ours to read
            continue
    return pids


@pytest.fixture
def ray_tmp(monkeypatch):
    """RAY_TMPDIR for a test's Ray instance (short: Ray's socket paths must fit 107 bytes)."""
    root = tempfile.mkdtemp(prefix='emray', dir='/tmp')
    monkeypatch.setenv('RAY_TMPDIR', root)
    yield root
    for pid in _processes_of(root):  # only after a failed test: leave nothing behind
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
    shutil.rmtree(root, ignore_errors=True)


def _assert_ray_is_gone(root: str):
    """The instance's processes (GCS, raylet, workers, agents) are all gone (it takes a moment)."""
    assert not ray.is_initialized()
    deadline = time.monotonic() + 60.0
    while _processes_of(root) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert _processes_of(root) == []


def test_pool_and_local_ray_give_the_same_json(tmp_path, ray_tmp):
    args = ('--seeds', '2', '--set', 'duration=20', '--jobs', '2')
    pool = _run(tmp_path / 'pool', 'homeostasis', *args)
    on_ray = _run(tmp_path / 'ray', 'homeostasis', *args, '--ray', 'local')
    assert pool['executor'] == {'kind': 'pool', 'jobs': 2}
    assert on_ray['executor'] == {'kind': 'ray', 'address': 'local', 'cpus': 2}
    assert [s['seed'] for s in on_ray['per_seed']] == [1, 2]
    # two different runs: an order mix-up would show
    assert pool['per_seed'][0] != pool['per_seed'][1]
    assert _numbers(on_ray) == _numbers(pool)
    assert sorted(os.listdir(tmp_path / 'ray')) == sorted(os.listdir(tmp_path / 'pool'))
    _assert_ray_is_gone(ray_tmp)


def test_a_sweep_gives_one_summary_per_point_the_same_on_ray(tmp_path, ray_tmp):
    args = ('--seeds', '1', '--sweep', 'duration=10,20', '--sweep', 'world=default,open_room',
            '--jobs', '2')
    pool = _run(tmp_path / 'pool', 'homeostasis', *args)
    assert pool['sweep'] == {'duration': [10.0, 20.0], 'world': ['default', 'open_room']}
    assert [entry['point'] for entry in pool['points']] == [
        {'duration': 10.0, 'world': 'default'}, {'duration': 10.0, 'world': 'open_room'},
        {'duration': 20.0, 'world': 'default'}, {'duration': 20.0, 'world': 'open_room'}]
    assert pool['params']['duration'] == 1800.0  # the base parameters, the points vary them
    # each point is what a run with those parameters alone gives
    alone = _run(tmp_path / 'alone', 'homeostasis', '--seeds', '1', '--set', 'duration=20',
                 '--set', 'world=open_room')
    last = pool['points'][3]
    assert {key: value for key, value in last.items() if key not in ('point', 'figures')} == {
        key: alone[key] for key in last if key not in ('point', 'figures')}
    assert (set(last) - {'point'}
            == set(alone) - {'experiment', 'params', 'seeds', 'jobs', *WHERE_AND_HOW_FAST})
    assert len({entry['mean_abs_drive'] for entry in pool['points']}) > 1
    # each point's figures in a directory of its own
    figures = [figure for entry in pool['points'] for figure in entry['figures']]
    assert len(set(figures)) == len(figures) == 8
    assert all(os.path.getsize(tmp_path / 'pool' / figure) > 1000 for figure in figures)
    assert os.path.dirname(last['figures'][0]) == 'duration=20.0,world=open_room'

    on_ray = _run(tmp_path / 'ray', 'homeostasis', *args, '--ray', 'local')
    assert on_ray['executor']['kind'] == 'ray'
    assert _numbers(on_ray) == _numbers(pool)
    _assert_ray_is_gone(ray_tmp)


def test_a_parameter_cannot_be_both_set_and_swept(tmp_path, capsys):
    code = experiment_main(['homeostasis', '--out', str(tmp_path), '--no-progress',
                            '--set', 'duration=10', '--sweep', 'duration=10,20'])
    assert code == 1 and 'both --set and --sweep' in capsys.readouterr().err
    assert experiment_main(['homeostasis', '--out', str(tmp_path), '--sweep', 'nothing=1,2']) == 1
    assert not os.path.exists(tmp_path / 'homeostasis.json')


def test_an_unreachable_cluster_is_a_one_line_error(tmp_path, capsys, ray_tmp):
    code = experiment_main(['homeostasis', '--out', str(tmp_path), '--no-progress',
                            '--set', 'duration=5', '--ray', '127.0.0.1:1'])
    err = capsys.readouterr().err
    assert code == 1 and "cannot join the Ray cluster at '127.0.0.1:1'" in err
    _assert_ray_is_gone(ray_tmp)


def test_a_local_instance_runs_while_the_executor_is_open_and_ends_with_it(ray_tmp):
    with RayExecutor('local', num_cpus=1) as executor:
        # what _assert_ray_is_gone looks for
        assert ray.is_initialized() and _processes_of(ray_tmp)
        assert (executor.map(math.sqrt, [9.0, 1.0, 4.0], Progress(3, 't', enabled=False))
                == [3.0, 1.0, 2.0])
        assert executor.describe() == {'kind': 'ray', 'address': 'local', 'cpus': 1}
    _assert_ray_is_gone(ray_tmp)


def test_bench_reports_seeds_per_minute_on_the_pool_and_on_local_ray(ray_tmp):
    rates = bench.sweep_seeds_per_minute(duration=2.0, seeds=2)
    assert set(rates) == {'sweep_seeds_per_minute_pool', 'sweep_seeds_per_minute_ray'}
    assert all(rate > 0 for rate in rates.values())
    _assert_ray_is_gone(ray_tmp)


def test_workers_that_cannot_import_the_experiment_are_a_one_line_error(
        tmp_path, ray_tmp, monkeypatch):
    """A connection used, left open, whose workers lack the driver's module: the error says so."""
    (tmp_path / 'only_the_driver_has_it.py').write_text('def task(x):\n    return x\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    import only_the_driver_has_it
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False,
             runtime_env={'env_vars': {'PYTHONPATH': os.path.dirname(ray.__path__[0])}})
    try:
        with RayExecutor('auto') as executor:
            with pytest.raises(ExperimentError, match='cannot import the experiment') as caught:
                executor.map(only_the_driver_has_it.task, [1], Progress(1, 't', enabled=False))
        assert "No module named 'only_the_driver_has_it'" in str(caught.value)
        assert '\n' not in str(caught.value)
        assert ray.is_initialized()                       # not this executor's to end
    finally:
        ray.shutdown()
    _assert_ray_is_gone(ray_tmp)
