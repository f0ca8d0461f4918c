"""The grid world of paper §6.1: layout, Fig. 4, the explorative rule, trails, eq. (9), the CLI."""
import json
import os

import numpy as np
import pytest

from emobot_experiments import gridworld as gw
from emobot_experiments.experiment import main as experiment_main
from emobot_experiments.framework import ExperimentError


@pytest.fixture(scope='module')
def free():
    return gw.load_grid()


@pytest.fixture(scope='module')
def attractors(free):
    return gw.reactive_attractors(free)


def test_layout_is_26_by_22_with_419_connected_free_cells(free):
    assert free.shape == (22, 26)
    assert int(free.sum()) == 419
    assert (not free[0].any() and not free[-1].any() and not free[:, 0].any()
            and not free[:, -1].any())
    xs, ys = gw.free_cells(free)
    seen, todo = {(xs[0], ys[0])}, [(xs[0], ys[0])]
    while todo:                                   # 4-connected flood fill
        x, y = todo.pop()
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if free[y + dy, x + dx] and (x + dx, y + dy) not in seen:
                seen.add((x + dx, y + dy))
                todo.append((x + dx, y + dy))
    assert len(seen) == 419


def _open_grid():
    grid = np.zeros((7, 7), dtype=bool)
    grid[1:-1, 1:-1] = True
    return grid


@pytest.mark.parametrize('left, front, right, heading, moved', [
    (0, 0, 0, 2, True), (0, 0, 1, 2, True), (0, 1, 0, 3, True), (0, 1, 1, 3, True),
    (1, 0, 0, 2, True), (1, 0, 1, 2, True), (1, 1, 0, 1, True), (1, 1, 1, 5, False),
])
def test_reactive_step_follows_fig4(left, front, right, heading, moved):
    grid = _open_grid()
    x, y = 3, 3                                   # heading north (2): ahead are NW, N, NE
    grid[y - 1, x - 1] = not left
    grid[y - 1, x] = not front
    grid[y - 1, x + 1] = not right
    nx, ny, nh = gw.reactive_step(grid, np.array([x]), np.array([y]), np.array([2]))
    assert nh[0] == heading
    if moved:
        assert (nx[0], ny[0]) == (x + gw.DX[heading], y + gw.DY[heading])
        assert grid[ny[0], nx[0]]
    else:
        assert (nx[0], ny[0]) == (x, y)


def test_explorative_step_takes_the_least_visited_neighbour_and_prefers_small_turns():
    grid = _open_grid()
    visits = np.ones((1,) + grid.shape, dtype=np.int32)
    x, y, h = np.array([3]), np.array([3]), np.array([0])
    assert gw.explorative_step(grid, visits, x, y, h)[2][0] == 0      # all equal: straight on
    visits[0, 3, 4] = 5                                                # east well trodden
    assert gw.explorative_step(grid, visits, x, y, h)[2][0] == 1      # 45° left before 45° right
    visits[0, 4, 2] = 0                                                # south-west never visited
    nx, ny, nh = gw.explorative_step(grid, visits, x, y, h)
    assert (nx[0], ny[0], nh[0]) == (2, 4, 5)
    grid[4, 2] = False  # ...unless it is an obstacle
    assert gw.explorative_step(grid, visits, x, y, h)[2][0] == 1


def test_every_state_of_r_ends_on_a_closed_trail(free, attractors):
    cycle_of, attractor, cycles, _ = attractors
    xs, ys = gw.free_cells(free)
    states = gw.state_index(free, np.repeat(xs, 8), np.repeat(ys, 8),
                            np.tile(np.arange(8), len(xs)))
    assert (attractor[states] >= 0).all()
    width = free.shape[1]
    for number, cycle in enumerate(cycles):
        s = np.array(cycle)
        nx, ny, nh = gw.reactive_step(free, (s // 8) % width, (s // 8) // width, s % 8)
        successor = gw.state_index(free, nx, ny, nh)
        assert (successor == np.roll(s, -1)).all()
        assert (cycle_of[s] == number).all()


def test_explorative_coverage_reaches_the_target_from_every_start(free):
    xs, ys = gw.free_cells(free)
    steps = gw.explorative_steps_to(free, xs[:20], ys[:20], 0, 377, 20000)
    assert (steps >= 376).all()                     # at least one new cell per step
    robots = gw.Robots(free, xs[:1], ys[:1], 0)
    for _ in range(int(steps[0])):
        robots.move_to(*gw.explorative_step(free, robots.visits, robots.x, robots.y, robots.h))
    assert robots.distinct[0] == 377 and robots.visits[0].sum() == steps[0] + 1
    with pytest.raises(ExperimentError, match='did not reach'):
        gw.explorative_steps_to(free, xs[:2], ys[:2], 0, 377, 50)


def test_curiosity_switching_matches_the_pure_behaviours_at_its_extremes(free, attractors):
    cycle_of, attractor, cycles, longest = attractors
    xs, ys = gw.free_cells(free)
    window = longest + max(len(c) for c in cycles)
    never = gw.combined_outcomes(free, xs, ys, 0, 0.0, 0.0, 1.0, 0.0, window + 1, window, cycle_of)
    assert (never == attractor[gw.state_index(free, xs, ys, 0)]).all()
    always = gw.combined_outcomes(free, xs, ys, 0, 0.0, 0.0, -1.0, 0.0, window + 1, window,
                                  cycle_of)
    assert (always == -1).all()
    # p > 0 and q = 0: curiosity rises by p a step, so from 0 it crosses 1 after 1/p steps.
    late = gw.combined_outcomes(free, xs, ys, 0, 0.01, 0.0, 1.0, 0.0, 99, 1, cycle_of)
    on_trail = late >= 0  # R only so far: on its trail unless still in transit
    assert on_trail.sum() > 300
    assert (late[on_trail] == attractor[gw.state_index(free, xs, ys, 0)][on_trail]).all()
    soon = gw.combined_outcomes(free, xs, ys, 0, 0.01, 0.0, 1.0, 0.0, 120, 1, cycle_of)
    assert (soon == -1).all()


def test_bad_grid_files_are_rejected_with_file_and_line(tmp_path):
    ragged = tmp_path / 'ragged.txt'
    ragged.write_text('#####\n#..#\n#####\n')
    with pytest.raises(ExperimentError, match=r'ragged.txt:2'):
        gw.load_grid(str(ragged))
    odd = tmp_path / 'odd.txt'
    odd.write_text('####\n#.x#\n####\n')
    with pytest.raises(ExperimentError, match=r"odd.txt:2: unknown cell character\(s\) 'x'"):
        gw.load_grid(str(odd))
    leaky = tmp_path / 'leaky.txt'
    leaky.write_text('####\n#...\n####\n')
    with pytest.raises(ExperimentError, match='boundary'):
        gw.load_grid(str(leaky))
    with pytest.raises(ExperimentError, match='cannot read'):
        gw.load_grid(str(tmp_path / 'missing.txt'))


def test_cli_reduced_run_writes_json_and_figures(tmp_path, capsys):
    out = tmp_path / 'out'
    code = experiment_main(['gridworld', '--out', str(out), '--jobs', '2', '--no-progress',
                            '--set', 'p_values=0,0.05', '--set', 'q_values=-0.5,0',
                            '--set', 'combined_steps=300'])
    assert code == 0
    document = json.loads((out / 'gridworld.json').read_text())
    for key in ('free_cells', 'explorative_mean_steps_to_90pct', 'reactive_trails', 'outcome_map',
                'trails'):
        assert key in document
    assert document['free_cells'] == 419
    assert document['coverage_target_cells'] == 377
    assert 376 < document['explorative_mean_steps_to_90pct'] < 20000
    assert document['reactive_trails'] == len([t for t in document['trails'] if t['starts'] > 0])
    assert sum(t['starts'] for t in document['trails']) == 419
    assert len(document['outcome_map']) == 4
    for cell in document['outcome_map']:
        assert sum(cell['counts'].values()) == 419
    zero = [c for c in document['outcome_map'] if c['p'] == 0.0]
    assert all('X' not in c['counts'] for c in zero)          # no rise in curiosity: trails only
    for name in document['figures']:
        assert os.path.getsize(out / name) > 1000
    assert json.loads(capsys.readouterr().out)['free_cells'] == 419


def test_cli_rejects_unknown_and_malformed_parameters(tmp_path, capsys):
    assert experiment_main(['gridworld', '--out', str(tmp_path), '--set', 'bogus=1']) == 1
    assert "unknown parameter 'bogus'" in capsys.readouterr().err
    assert experiment_main(['gridworld', '--out', str(tmp_path), '--set', 'threshold=high']) == 1
    assert "parameter 'threshold'" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_cli_lists_the_parameters(capsys):
    assert experiment_main(['gridworld', '--list-params']) == 0
    out = capsys.readouterr().out
    assert (out.startswith('gridworld: ') and 'threshold = 1.0' in out
            and 'combined_steps = 2000' in out)


def test_installed_executable_finds_its_grid(tmp_path):
    """The installed package carries gridworld.txt (package_data), as a fresh clone needs."""
    import subprocess
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    exe = os.path.join(root, 'install', 'emobot_experiments', 'lib', 'emobot_experiments',
                       'experiment')
    done = subprocess.run([exe, 'gridworld', '--out', str(tmp_path), '--no-progress',
                           '--jobs', '1', '--set', 'p_values=0', '--set', 'q_values=0',
                           '--set', 'combined_steps=50'],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)['free_cells'] == 419
    assert (tmp_path / 'gridworld.json').exists()
