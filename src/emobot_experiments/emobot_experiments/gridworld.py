"""The grid-world EMOBOT of the paper's §6.1, and the experiment that reproduces Figs. 5 and 6.

The robot is one cell with one of 8 headings (45° steps). The reactive behaviour R
(Fig. 4) looks at the three cells ahead; the explorative behaviour X looks at the
visit counts M(x, y) of the 8 neighbours, turns towards the least visited free one
and moves onto it. Curiosity (9) decides between them. Both behaviours are
deterministic, so the grid world needs no seed. Every function works on a batch
of robots at once (numpy arrays, one entry per robot, each with its own visit
counts) so that all 419 starts run together.

Readings the paper leaves open (docs/experiments.md explains them):
- headings are counted counter-clockwise from east; "left" is +45°, "right" −45°;
- the escape turn of Fig. 4 (all three cells ahead blocked) turns 135° to the left
  and does not move in that step; every other row of Fig. 4 moves one cell;
- X breaks ties between equally visited cells by the smaller turn, left before right;
- a diagonal move between two blocked orthogonal cells is allowed (only the
  three cells ahead are sensed);
- M counts entries into a cell, the start cell counts as visited once;
- equation (9) uses M of the cell just entered: C(i+1) = C(i) + p + q·C(i)/M.
"""
import os

import numpy as np

from emobot_experiments.framework import ExperimentError, save_figure

GRID_FILE = os.path.join(os.path.dirname(__file__), 'gridworld.txt')

# Headings 0..7 counter-clockwise from east; rows grow downwards, so north is dy = -1.
DX = np.array([1, 1, 0, -1, -1, -1, 0, 1])
DY = np.array([0, -1, -1, -1, 0, 1, 1, 1])
HEADING_NAMES = ('E', 'NE', 'N', 'NW', 'W', 'SW', 'S', 'SE')

# Fig. 4, indexed by 4·left + 2·front + right (1 = obstacle): heading change in 45°
# steps and whether the robot moves one cell.
FIG4_TURN = np.array([0, 0, +1, +1, 0, 0, -1, +3])
FIG4_MOVE = np.array([1, 1, 1, 1, 1, 1, 1, 0])

# X: preference among the 8 neighbours by turn, relative heading 0 (straight),
# +1 (45° left), -1 (45° right), +2, -2, +3, -3, 4 (about turn).
_TURN_RANK = np.empty(8, dtype=np.int64)
_TURN_RANK[[0, 1, 7, 2, 6, 3, 5, 4]] = np.arange(8)


def load_grid(path: str = GRID_FILE) -> np.ndarray:
    """Free-cell mask (rows × columns, True = free) of a grid file ('#' obstacle, '.' free)."""
    try:
        with open(path) as handle:
            lines = [line.rstrip('\n') for line in handle]
    except OSError as error:
        raise ExperimentError(f'{path}: cannot read grid ({error.strerror})') from None
    # Comment lines start with '# ' (a grid row never has a space).
    rows = [(number, line) for number, line in enumerate(lines, 1)
            if line and not line.startswith('# ')]
    if not rows:
        raise ExperimentError(f'{path}: no grid rows')
    width = len(rows[0][1])
    for number, line in rows:
        if len(line) != width:
            raise ExperimentError(
                f'{path}:{number}: row has {len(line)} cells, the first row has {width}')
        bad = set(line) - {'#', '.'}
        if bad:
            raise ExperimentError(
                f"{path}:{number}: unknown cell character(s) {''.join(sorted(bad))!r}")
    free = np.array([[c == '.' for c in line] for _, line in rows], dtype=bool)
    if free[0].any() or free[-1].any() or free[:, 0].any() or free[:, -1].any():
        raise ExperimentError(f'{path}: the boundary must be all obstacles')
    return free


def free_cells(free: np.ndarray):
    """(x, y) arrays of all free cells, row-major."""
    ys, xs = np.nonzero(free)
    return xs, ys


def reactive_step(free, x, y, h):
    """Fig. 4: next (x, y, h) of each robot under the reactive behaviour R."""
    left, ahead, right = (h + 1) % 8, h, (h - 1) % 8
    code = (4 * ~free[y + DY[left], x + DX[left]]
            + 2 * ~free[y + DY[ahead], x + DX[ahead]]
            + ~free[y + DY[right], x + DX[right]]).astype(np.int64)
    h = (h + FIG4_TURN[code]) % 8
    move = FIG4_MOVE[code]
    return x + move * DX[h], y + move * DY[h], h


def explorative_step(free, visits, x, y, h):
    """X: turn towards the least visited free neighbour and move onto it."""
    robots = np.arange(len(x))
    neighbour_x = x[:, None] + DX[None, :]
    neighbour_y = y[:, None] + DY[None, :]
    counts = visits[robots[:, None], neighbour_y, neighbour_x].astype(np.int64)
    blocked = ~free[neighbour_y, neighbour_x]
    rank = _TURN_RANK[(np.arange(8)[None, :] - h[:, None]) % 8]
    score = np.where(blocked, np.iinfo(np.int64).max, counts * 8 + rank)
    heading = np.argmin(score, axis=1)
    return x + DX[heading], y + DY[heading], heading


class Robots:
    """A batch of grid robots, each with its own visit counts M."""

    def __init__(self, free, x, y, h):
        self.free = free
        self.x, self.y = np.asarray(x, dtype=np.int64).copy(), np.asarray(y, dtype=np.int64).copy()
        self.h = np.broadcast_to(np.asarray(h, dtype=np.int64), self.x.shape).copy()
        if not free[self.y, self.x].all():
            raise ExperimentError('a start cell is an obstacle')
        self.visits = np.zeros((len(self.x),) + free.shape, dtype=np.int32)
        self.index = np.arange(len(self.x))
        self.distinct = np.zeros(len(self.x), dtype=np.int64)
        self._enter()

    def _enter(self):
        here = (self.index, self.y, self.x)
        self.distinct += self.visits[here] == 0
        self.visits[here] += 1

    def here_count(self):
        return self.visits[self.index, self.y, self.x]

    def move_to(self, x, y, h):
        self.x, self.y, self.h = x, y, h
        self._enter()


def state_index(free, x, y, h):
    return (y * free.shape[1] + x) * 8 + h


def reactive_attractors(free):
    """The stable trails of R: every (cell, heading) state's cycle, by following Fig. 4.

    Returns (cycle_of_state, attractor_of_state, cycles, longest_transient): the first
    two are arrays over all state indices (−1 where not a free-cell state / not on a
    cycle), cycles a list of state-index lists in travel order.
    """
    xs, ys = free_cells(free)
    sx = np.repeat(xs, 8)
    sy = np.repeat(ys, 8)
    sh = np.tile(np.arange(8), len(xs))
    nx, ny, nh = reactive_step(free, sx, sy, sh)
    size = free.size * 8
    successor = np.full(size, -1, dtype=np.int64)
    successor[state_index(free, sx, sy, sh)] = state_index(free, nx, ny, nh)
    cycle_of = np.full(size, -1, dtype=np.int64)
    attractor = np.full(size, -1, dtype=np.int64)
    cycles, longest = [], 0
    for start in state_index(free, sx, sy, sh):
        if attractor[start] >= 0:
            continue
        path, seen = [], {}
        state = start
        while attractor[state] < 0 and state not in seen:
            seen[state] = len(path)
            path.append(state)
            state = successor[state]
        if attractor[state] >= 0:
            target = attractor[state]
            transient = path
        else:
            target = len(cycles)
            loop = path[seen[state]:]
            cycles.append(loop)
            cycle_of[loop] = target
            attractor[loop] = target
            transient = path[:seen[state]]
        attractor[transient] = target
        longest = max(longest, len(transient))
    return cycle_of, attractor, cycles, longest


def explorative_steps_to(free, starts_x, starts_y, heading, target_cells, max_steps):
    """Steps X needs from each start until it has visited ``target_cells`` distinct cells."""
    robots = Robots(free, starts_x, starts_y, heading)
    steps = np.full(len(starts_x), -1, dtype=np.int64)
    steps[robots.distinct >= target_cells] = 0
    for step in range(1, max_steps + 1):
        robots.move_to(*explorative_step(free, robots.visits, robots.x, robots.y, robots.h))
        steps[(steps < 0) & (robots.distinct >= target_cells)] = step
        if (steps >= 0).all():
            return steps
    raise ExperimentError(
        f'explorative behaviour did not reach {target_cells} cells within {max_steps} steps')


CURIOSITY_LIMIT = 1e9
"""Curiosity is clipped to ±this, far beyond any threshold, so that q > 0 cannot overflow."""


def combined_outcomes(free, starts_x, starts_y, heading, p, q, threshold, c0, steps, window,
                      cycle_of):
    """R and X switched by curiosity (9): the trail each start ends on, or −1 for explorative.

    A robot counts as caught in a trail when it used R only during the last ``window``
    steps (at least the longest transient plus the longest trail of R) and its final
    state lies on a cycle of R.
    """
    robots = Robots(free, starts_x, starts_y, heading)
    curiosity = np.full(len(starts_x), float(c0))
    last_explorative = np.full(len(starts_x), -1, dtype=np.int64)
    for step in range(steps):
        explore = curiosity > threshold
        rx, ry, rh = reactive_step(free, robots.x, robots.y, robots.h)
        ex, ey, eh = explorative_step(free, robots.visits, robots.x, robots.y, robots.h)
        robots.move_to(np.where(explore, ex, rx), np.where(explore, ey, ry),
                       np.where(explore, eh, rh))
        last_explorative[explore] = step
        curiosity = np.clip(curiosity + p + q * curiosity / robots.here_count(),    # eq. (9)
                            -CURIOSITY_LIMIT, CURIOSITY_LIMIT)
    on_trail = cycle_of[state_index(free, robots.x, robots.y, robots.h)]
    settled = (steps - 1 - last_explorative) >= window
    return np.where(settled & (on_trail >= 0), on_trail, -1)


# --- the experiment ---------------------------------------------------------------

NAME = 'gridworld'
DESCRIPTION = ('Paper §6.1: explorative coverage, reactive trails (Fig. 5), '
               'curiosity map over (p, q) (Fig. 6)')
DEFAULT_SEEDS = 1
HEADLINE = ('free_cells', 'explorative_mean_steps_to_90pct', 'reactive_trails')
PARAMS = {
    'start_heading': 0,            # index into HEADING_NAMES (0 = east) for every start
    'coverage': 0.9,               # fraction of free cells X must visit
    'max_steps': 20000,            # give up on X after this many steps (an error, never silent)
    'threshold': 1.0,              # curiosity above it selects X
    'initial_curiosity': 0.0,
    'combined_steps': 2000,        # steps of each (p, q) run
    'p_values': [0.0, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1],
    'q_values': [-1.0, -0.5, -0.2, -0.1, -0.05, 0.0, 0.05],
}


def tasks(params, seeds):
    if not 0 <= params['start_heading'] < 8:
        raise ExperimentError('start_heading must be 0..7 (45° steps counter-clockwise from east)')
    if not 0.0 < params['coverage'] <= 1.0:
        raise ExperimentError('coverage must be in (0, 1]')
    if params['combined_steps'] < 1 or not params['p_values'] or not params['q_values']:
        raise ExperimentError('combined_steps must be positive and p_values, q_values non-empty')
    base = {key: params[key]
            for key in ('start_heading', 'threshold', 'initial_curiosity', 'combined_steps')}
    return ([('baseline', dict(base, coverage=params['coverage'], max_steps=params['max_steps']))]
            + [('combined', dict(base, p=p, q=q))
               for q in params['q_values'] for p in params['p_values']])


def run_task(task):
    kind, args = task
    free = load_grid()
    xs, ys = free_cells(free)
    cycle_of, attractor, cycles, longest = reactive_attractors(free)
    if kind == 'baseline':
        target = int(round(args['coverage'] * len(xs)))
        steps = explorative_steps_to(free, xs, ys, args['start_heading'], target,
                                     args['max_steps'])
        reached = attractor[state_index(free, xs, ys, args['start_heading'])]
        return {'target_cells': target, 'steps': steps.tolist(),
                'trail_of_start': reached.tolist(),
                'trail_of_any_heading': sorted(set(attractor[attractor >= 0].tolist())),
                'cycles': [[int(s) for s in c] for c in cycles], 'longest_transient': longest}
    window = longest + max(len(c) for c in cycles)
    outcome = combined_outcomes(free, xs, ys, args['start_heading'], args['p'], args['q'],
                                args['threshold'], args['initial_curiosity'],
                                args['combined_steps'], window, cycle_of)
    return {'p': args['p'], 'q': args['q'], 'outcome': outcome.tolist()}


def _trail_labels(baseline):
    """Letters A, B, C, ... for all trails of R, the one most starts reach first."""
    reached = baseline['trail_of_start']
    order = sorted(range(len(baseline['cycles'])), key=lambda c: (-reached.count(c), c))
    return {cycle: chr(ord('A') + i) if i < 26 else f'T{i}' for i, cycle in enumerate(order)}


def summarise(params, seeds, results):
    baseline, grid = results[0], results[1:]
    free = load_grid()
    labels = _trail_labels(baseline)
    steps = np.array(baseline['steps'])
    trails = []
    for cycle, letter in labels.items():
        states = baseline['cycles'][cycle]
        trails.append({'label': letter, 'length_steps': len(states),
                       'cells': len({s // 8 for s in states}),
                       'starts': baseline['trail_of_start'].count(cycle)})
    outcome_map = []
    for cell in grid:
        counts = {}
        for value in cell['outcome']:
            key = 'X' if value < 0 else labels[value]
            counts[key] = counts.get(key, 0) + 1
        outcome_map.append(
            {'p': cell['p'], 'q': cell['q'], 'counts': dict(sorted(counts.items()))})
    return {
        'deterministic': True,
        'grid_size': [int(free.shape[1]), int(free.shape[0])],
        'free_cells': int(free.sum()),
        'coverage_target_cells': baseline['target_cells'],
        'explorative_mean_steps_to_90pct': round(float(steps.mean()), 1),
        'explorative_steps_min_median_max': [int(steps.min()), float(np.median(steps)),
                                             int(steps.max())],
        'reactive_trails': len(set(baseline['trail_of_start'])),
        'reactive_trails_any_heading': len(baseline['trail_of_any_heading']),
        'trails': trails,
        'outcome_map': outcome_map,
        'paper': {'free_cells': 419, 'explorative_mean_steps_to_90pct': 550, 'reactive_trails': 3},
    }


def figures(params, summary, results, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.colors import ListedColormap
    import matplotlib.pyplot as plt

    baseline = results[0]
    free = load_grid()
    labels = _trail_labels(baseline)
    palette = plt.get_cmap('tab10')
    colour = {letter: palette(i % 10) for i, letter in enumerate(labels.values())}
    colour['X'] = (0.85, 0.85, 0.85, 1.0)
    paths = []

    fig, (ax_trails, ax_starts) = plt.subplots(1, 2, figsize=(12, 5))
    for ax in (ax_trails, ax_starts):
        ax.imshow(~free, cmap=ListedColormap(['white', 'dimgray']), interpolation='nearest')
        ax.set_xticks([]), ax.set_yticks([])
    width = free.shape[1]
    for cycle, letter in labels.items():
        states = baseline['cycles'][cycle] + baseline['cycles'][cycle][:1]
        cx = [(s // 8) % width for s in states]
        cy = [(s // 8) // width for s in states]
        ax_trails.plot(cx, cy, '-o', color=colour[letter], lw=2, ms=3, label=f'trail {letter}')
        ax_trails.annotate(letter, (cx[0], cy[0]), color=colour[letter], fontsize=14,
                           weight='bold', xytext=(4, 4), textcoords='offset points')
    ax_trails.set_title('Reactive behaviour R: the stable trails (cf. Fig. 5)')
    ax_trails.legend(loc='lower left', fontsize=8)
    xs, ys = free_cells(free)
    start_map = np.full(free.shape + (4,), 1.0)
    start_map[~free] = (0.4, 0.4, 0.4, 1.0)
    for x, y, cycle in zip(xs, ys, baseline['trail_of_start']):
        start_map[y, x] = colour[labels[cycle]]
    ax_starts.imshow(start_map, interpolation='nearest')
    ax_starts.set_title(
        f'Trail reached from each start cell (heading {HEADING_NAMES[params["start_heading"]]})')
    paths.append(save_figure(fig, os.path.join(out_dir, 'gridworld_trails.png')))

    p_values, q_values = params['p_values'], params['q_values']
    keys = list(labels.values()) + ['X']
    majority = np.zeros((len(q_values), len(p_values)), dtype=np.int64)
    fig, ax = plt.subplots(figsize=(1.3 * len(p_values) + 2, 0.8 * len(q_values) + 1.5))
    for cell in summary['outcome_map']:
        row, col = q_values.index(cell['q']), p_values.index(cell['p'])
        counts = cell['counts']
        majority[row, col] = keys.index(max(counts, key=counts.get))
        text = ','.join(k for k in keys if k in counts)
        ax.text(col, row, text, ha='center', va='center', fontsize=8)
    ax.imshow(majority, cmap=ListedColormap([colour[k] for k in keys]), vmin=-0.5,
              vmax=len(keys) - 0.5, origin='lower', aspect='auto')
    ax.set_xticks(range(len(p_values)), [f'{p:g}' for p in p_values])
    ax.set_yticks(range(len(q_values)), [f'{q:g}' for q in q_values])
    ax.set_xlabel('p'), ax.set_ylabel('q')
    ax.set_title(f'Outcome over all starts after {params["combined_steps"]} steps, threshold '
                 f'{params["threshold"]:g} (cf. Fig. 6)\n'
                 'colour: most frequent; text: every outcome reached')
    paths.append(save_figure(fig, os.path.join(out_dir, 'gridworld_pq_map.png')))

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.hist(baseline['steps'], bins=30, color='tab:blue')
    ax.axvline(summary['explorative_mean_steps_to_90pct'], color='k', ls='--', label='mean (ours)')
    ax.axvline(550, color='tab:red', ls=':', label='paper: 550')
    ax.set_xlabel(
        f'steps of X to visit {baseline["target_cells"]} of {summary["free_cells"]} cells')
    ax.set_ylabel('start cells'), ax.legend()
    paths.append(save_figure(fig, os.path.join(out_dir, 'gridworld_explorative.png')))
    return paths
