"""The experiment framework: parameter overrides, parallel tasks, atomic output, progress."""
import io
import json
import math
import os

import pytest

from emobot_common.files import write_json_atomic

from emobot_experiments.framework import (
    ExperimentError,
    PoolExecutor,
    Progress,
    RayExecutor,
    make_executor,
    parse_overrides,
    parse_sweep,
    point_label,
    run_tasks,
    sweep_points,
)

DEFAULTS = {'n': 3, 'x': 0.5, 'name': 'a', 'flag': False, 'values': [1.0, 2.0]}


def test_overrides_are_typed_like_their_defaults():
    params = parse_overrides(DEFAULTS, ['n=7', 'x=1e-3', 'name=b', 'flag=true', 'values=0,0.5,2'])
    assert params == {'n': 7, 'x': 0.001, 'name': 'b', 'flag': True, 'values': [0.0, 0.5, 2.0]}
    assert DEFAULTS['n'] == 3                     # the defaults are not touched


@pytest.mark.parametrize('pair, message', [
    ('n', 'key=value'), ('m=1', "unknown parameter 'm'"), ('n=1.5', "parameter 'n'"),
    ('x=nan', 'NaN'), ('flag=maybe', "parameter 'flag'"), ('values=1,b', "parameter 'values'"),
])
def test_bad_overrides_name_the_parameter(pair, message):
    with pytest.raises(ExperimentError, match=message):
        parse_overrides(DEFAULTS, [pair])


def test_parallel_tasks_come_back_in_task_order():
    tasks = [9.0, 1.0, 16.0, 4.0, 25.0]
    serial = run_tasks(math.sqrt, tasks, 1, Progress(len(tasks), 't', enabled=False))
    parallel = run_tasks(math.sqrt, tasks, 2, Progress(len(tasks), 't', enabled=False))
    assert serial == parallel == [3.0, 1.0, 4.0, 2.0, 5.0]


def test_json_is_written_atomically_and_nan_is_refused(tmp_path):
    path = tmp_path / 'sub' / 'r.json'
    write_json_atomic(str(path), {'a': 1})
    assert json.loads(path.read_text()) == {'a': 1}
    with pytest.raises(ValueError):
        write_json_atomic(str(path), {'a': float('nan')})
    assert json.loads(path.read_text()) == {'a': 1}      # the old result survives
    assert [p.name for p in path.parent.iterdir()] == ['r.json']


def test_progress_bar_counts_to_the_total():
    stream = io.StringIO()
    progress = Progress(4, 'exp', stream=stream, enabled=True)
    for _ in range(4):
        progress.advance()
    text = stream.getvalue()
    assert '4/4' in text and text.endswith('\n') and '[' + '#' * 30 + ']' in text
    quiet = io.StringIO()
    Progress(2, 'exp', stream=quiet, enabled=False).advance()
    assert quiet.getvalue() == ''


def test_results_are_readable_by_others(tmp_path):
    path = tmp_path / 'r.json'
    old = os.umask(0o022)
    try:
        write_json_atomic(str(path), {'a': 1})
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644


def test_a_sweep_is_typed_like_the_defaults_and_its_grid_is_the_product():
    axes = parse_sweep(DEFAULTS, ['n=1,2', 'name=a,b,c'])
    assert axes == [('n', [1, 2]), ('name', ['a', 'b', 'c'])]
    points = sweep_points(axes)
    assert points == [{'n': 1, 'name': 'a'}, {'n': 1, 'name': 'b'}, {'n': 1, 'name': 'c'},
                      {'n': 2, 'name': 'a'}, {'n': 2, 'name': 'b'}, {'n': 2, 'name': 'c'}]
    # semicolons separate the values when the values hold commas of their own (a list-valued
    # parameter)
    assert parse_sweep(DEFAULTS, ['values=0,1;2']) == [('values', [[0.0, 1.0], [2.0]])]
    assert parse_sweep(DEFAULTS, ['x=0.5']) == [('x', [0.5])]
    assert sweep_points([]) == [{}]


@pytest.mark.parametrize('pairs, message', [
    (['n'], 'key=v1'),
    (['n=1,1'], 'repeated'),
    (['n=1,'], 'empty'),
    (['m=1,2'], "unknown parameter 'm'"),
    (['n=1,1.5'], "parameter 'n'"),
    (['n=1', 'n=2'], 'twice'),
])
def test_bad_sweeps_are_refused(pairs, message):
    with pytest.raises(ExperimentError, match=message):
        parse_sweep(DEFAULTS, pairs)


def test_a_grid_point_names_a_directory():
    assert (point_label({'duration': 60.0, 'world': '/tmp/my world.yaml'})
            == 'duration=60.0,world=_tmp_my_world.yaml')
    assert point_label({'values': [0.0, 1.0]}) == 'values=0.0;1.0'


def test_the_executor_is_the_pool_unless_ray_is_asked_for():
    assert (isinstance(make_executor(None, 3), PoolExecutor)
            and make_executor(None, 3).describe() == {'kind': 'pool', 'jobs': 3})
    ray = make_executor('local', 2)
    assert isinstance(ray, RayExecutor) and (ray.address, ray.num_cpus) == ('local', 2)
