"""analyze BAG [--out DIR]: plots and a summary of a recorded EMOBOT run.

Writes into DIR (default BAG/analysis):
- trajectory.png: the ground-truth path over the arena (outline from arena/markers),
  coloured by the active behaviour;
- internal_values.png: the four drives and the four emotions over time (paper §4.2-4.3);
- behaviour_timeline.png: which behaviour was active when;
- priority_matrix.png: the selector's learned priority matrix (last selector/matrix);
- summary.json: food found, home visits, contacts, time per behaviour, mean absolute
  drive, distance travelled, duration.

Times are header stamps where a message has one (simulated time under the
simulator) and log times otherwise. Which topic each figure comes from is listed
in docs/recording.md; a figure whose topics are missing from the bag is skipped
with a note, the summary then says null for what it cannot know.
"""
import argparse
import bisect
import json
import math
import os
import sys
from typing import Dict, List, Optional, Sequence, Tuple

from emobot_common import contract
from emobot_common.files import replacing, write_json_atomic

from emobot_bag.bag import BagError
from emobot_bag.reading import bag_topics, read_messages, time_span

CONTRACT_TOPICS = {
    'truth': contract.TOPIC_GROUND_TRUTH, 'odom': contract.TOPIC_ODOM,
    'markers': contract.TOPIC_MARKERS, 'behaviour': contract.TOPIC_BEHAVIOUR,
    'selection': contract.TOPIC_SELECTION, 'ivs': contract.TOPIC_IVS_STATE,
    'matrix': contract.TOPIC_SELECTOR_MATRIX, 'matrix_info': contract.TOPIC_SELECTOR_MATRIX_INFO,
    'virtual': contract.TOPIC_VIRTUAL_STATE, 'contacts': contract.TOPIC_CONTACTS,
}
CONTRACT_TOPICS.update({'ivs/' + n: contract.ivs_topic(n) for n in contract.INTERNAL_VALUES})
CONTRACT_TOPICS.update({'virtual/' + n: contract.virtual_topic(n) for n in ('food', 'home')})
FALLBACK_FOR = {'odom': 'truth', 'behaviour': 'selection', 'virtual/food': 'virtual',
                'virtual/home': 'virtual', **{'ivs/' + n: 'ivs' for n in contract.INTERNAL_VALUES}}
"""Topics read only when the better topic (stamped, one message per tick) is not in the bag."""
LAST_ONLY = ('markers', 'matrix', 'matrix_info')


ROBOT_MARKERS = ('robot', 'beams')
"""Marker namespaces that show the robot itself, not the arena (emobot_sim/markers.py)."""


def resolve(name: str, namespace: str = '') -> str:
    """Absolute topic name of a contract (relative) name under a namespace."""
    if name.startswith('/'):
        return name
    ns = namespace.strip('/')
    return f'/{ns}/{name}' if ns else f'/{name}'


# --- pure computations ------------------------------------------------------------

def rising_edges(values: Sequence[bool]) -> int:
    """How often a binary signal switches on (a Food discovery, a Home visit)."""
    count, previous = 0, False
    for value in values:
        if value and not previous:
            count += 1
        previous = bool(value)
    return count


def path_length(points: Sequence[Tuple[float, float]]) -> float:
    return sum(math.hypot(x1 - x0, y1 - y0) for (x0, y0), (x1, y1) in zip(points, points[1:]))


def segments(timeline: Sequence[Tuple[float, str]],
             t_end: float) -> List[Tuple[str, float, float]]:
    """(behaviour, start, end) runs: each point holds until the next (the last until t_end),
    consecutive points of the same behaviour merged."""
    runs: List[Tuple[str, float, float]] = []
    for i, (t, name) in enumerate(timeline):
        until = timeline[i + 1][0] if i + 1 < len(timeline) else max(t, t_end)
        if runs and runs[-1][0] == name:
            runs[-1] = (name, runs[-1][1], until)
        else:
            runs.append((name, t, until))
    return runs


def time_per_behaviour(timeline: Sequence[Tuple[float, str]], t_end: float) -> Dict[str, float]:
    """Seconds per behaviour over the timeline's segments."""
    totals: Dict[str, float] = {}
    for name, start, end in segments(timeline, t_end):
        totals[name] = totals.get(name, 0.0) + (end - start)
    return totals


def behaviours_at(timeline: Sequence[Tuple[float, str]],
                  times: Sequence[float]) -> List[Optional[str]]:
    """The behaviour active at each of the times (None before the first choice)."""
    keys = [p[0] for p in timeline]
    result = []
    for t in times:
        index = bisect.bisect_right(keys, t) - 1
        result.append(timeline[index][1] if index >= 0 else None)
    return result


def mean_abs(values: Sequence[float]) -> Optional[float]:
    finite = [abs(v) for v in values if math.isfinite(v)]
    return sum(finite) / len(finite) if finite else None


def matrix_rows(axes: Sequence[str], levels: Sequence[str]) -> List[str]:
    """Row labels of the priority matrix: boxes row-major over the axes, 'fatigue=vL,hunger=L'."""
    rows = ['']
    for axis in axes:
        rows = [f'{r},{axis}={lv}' if r else f'{axis}={lv}' for r in rows for lv in levels]
    return rows


# --- extracting series from the decoded messages ------------------------------------
# `messages` maps the keys of CONTRACT_TOPICS to [(time s, log time ns, decoded message)].

def _binary_series(messages, key: str) -> List[bool]:
    """Food/Home per tick from virtual/state (stamped), else from virtual/<name> Bools."""
    state = messages.get('virtual')
    if state:
        return [bool(getattr(m, key)) for _, _, m in state]
    return [bool(m.data) for _, _, m in messages.get('virtual/' + key, [])]


def _ivs_series(messages) -> Dict[str, List[Tuple[float, float]]]:
    series: Dict[str, List[Tuple[float, float]]] = {name: [] for name in contract.INTERNAL_VALUES}
    state = messages.get('ivs')
    if state:
        for t, _, msg in state:
            values = dict(zip(msg.names, msg.values))
            for name in contract.INTERNAL_VALUES:
                if name in values:
                    series[name].append((t, values[name]))
    else:
        for name in contract.INTERNAL_VALUES:
            series[name] = [(t, m.data) for t, _, m in messages.get('ivs/' + name, [])]
    return series


def _timeline(messages) -> Tuple[List[Tuple[float, str]], Optional[float]]:
    """(behaviour timeline, its end): per tick from selection (stamped), else latched changes."""
    selection = messages.get('selection')
    if selection:
        points = []
        for t, _, msg in selection:
            if msg.behaviour:
                points.append((t, msg.behaviour))
        if points:
            return points, points[-1][0]
    changes = [(t, m.data) for t, _, m in messages.get('behaviour', [])]
    return changes, None


def _path(messages) -> List[Tuple[float, float, float]]:
    odometry = messages.get('truth') or messages.get('odom', [])
    poses = [(t, m.pose.pose.position.x, m.pose.pose.position.y) for t, _, m in odometry]
    return [p for p in poses if math.isfinite(p[1]) and math.isfinite(p[2])]


def summarize(messages, span: Tuple[float, float]) -> dict:
    """The numbers of summary.json from the decoded messages of a run."""
    path = _path(messages)
    timeline, timeline_end = _timeline(messages)
    ivs = _ivs_series(messages)
    contacts = messages.get('contacts', [])
    drives = {name: mean_abs([v for _, v in ivs[name]]) for name in contract.DRIVES}
    known = [v for v in drives.values() if v is not None]
    food = _binary_series(messages, 'food')
    home = _binary_series(messages, 'home')
    return {
        'food_found': rising_edges(food) if food else None,
        'home_visits': rising_edges(home) if home else None,
        'contacts': int(max(m.count for _, _, m in contacts)) if contacts else None,
        'time_per_behaviour': time_per_behaviour(
            timeline, timeline_end if timeline_end is not None else span[1]) if timeline else None,
        'mean_abs_drive': sum(known) / len(known) if known else None,
        'mean_abs_drive_each': drives,
        'distance_travelled': path_length([(x, y) for _, x, y in path]) if path else None,
        'duration': (path[-1][0] - path[0][0]) if path else span[1] - span[0],
    }


# --- plots -----------------------------------------------------------------------

def _colours(names):
    import matplotlib
    cmap = matplotlib.colormaps['tab10' if len(names) <= 10 else 'tab20']
    return {name: cmap(i % cmap.N) for i, name in enumerate(sorted(names))}


def _marker_shapes(messages):
    """Outline pieces of the last arena/markers array: ('line', xs, ys, colour) for the line
    markers, ('fill', xs, ys, colour) for boxes and discs seen from above."""
    arrays = messages.get('markers')
    if not arrays:
        return []
    shapes = []
    for marker in arrays[-1][2].markers:
        if marker.action != 0 or marker.ns in ROBOT_MARKERS:    # ADD/MODIFY of the arena only
            continue
        p, q = marker.pose.position, marker.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        c, s = math.cos(yaw), math.sin(yaw)

        def place(x, y):
            return p.x + c * x - s * y, p.y + s * x + c * y

        colour = (marker.color.r, marker.color.g, marker.color.b, marker.color.a or 1.0)
        if marker.type in (4, 5):          # LINE_STRIP, LINE_LIST
            pts = [place(pt.x, pt.y) for pt in marker.points]
            pairs = ([pts] if marker.type == 4
                     else [pts[i:i + 2] for i in range(0, len(pts) - 1, 2)])
            shapes += [('line', [a for a, _ in seg], [b for _, b in seg], colour) for seg in pairs]
        elif marker.type == 1:             # CUBE: a box seen from above
            hx, hy = marker.scale.x / 2, marker.scale.y / 2
            corners = [place(x, y)
                       for x, y in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy))]
            shapes.append(('fill', [a for a, _ in corners], [b for _, b in corners], colour))
        elif marker.type in (2, 3):        # SPHERE, CYLINDER: a disc
            r = marker.scale.x / 2
            ring = [place(r * math.cos(a / 24 * 2 * math.pi), r * math.sin(a / 24 * 2 * math.pi))
                    for a in range(25)]
            shapes.append(('fill', [a for a, _ in ring], [b for _, b in ring], colour))
    return shapes


def plot_all(messages, span: Tuple[float, float], out_dir: str):
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.collections import LineCollection
    import matplotlib.pyplot as plt

    written, notes = [], []
    timeline, timeline_end = _timeline(messages)
    colours = _colours({name for _, name in timeline})

    def save(fig, name):
        path = os.path.join(out_dir, name)
        try:
            with replacing(path) as tmp:
                fig.savefig(tmp, dpi=110, bbox_inches='tight')
        finally:
            plt.close(fig)
        written.append(path)

    path = _path(messages)
    shapes = _marker_shapes(messages)
    if path or shapes:
        fig, ax = plt.subplots(figsize=(7, 7))
        for kind, xs, ys, colour in shapes:
            if kind == 'line':
                ax.plot(xs, ys, color=colour[:3], linewidth=2)
            else:
                ax.fill(xs, ys, color=colour[:3], alpha=min(colour[3], 0.6))
        if len(path) > 1:
            pieces = [[(a[1], a[2]), (b[1], b[2])] for a, b in zip(path, path[1:])]
            seg_colours = [colours.get(name, (0.5, 0.5, 0.5, 1.0))
                           for name in behaviours_at(timeline, [p[0] for p in path[:-1]])]
            ax.add_collection(LineCollection(pieces, colors=seg_colours, linewidths=2))
            ax.plot(path[0][1], path[0][2], 'k^', label='start')
            for name, colour in colours.items():
                ax.plot([], [], color=colour, linewidth=3, label=name)
            ax.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize=8)
        ax.set_aspect('equal')
        ax.autoscale_view()
        ax.set_xlabel('x (m, world)')
        ax.set_ylabel('y (m, world)')
        ax.set_title('Trajectory coloured by active behaviour')
        save(fig, 'trajectory.png')
    else:
        notes.append('trajectory.png: no ground_truth/odom, odom or arena/markers in the bag')

    ivs = _ivs_series(messages)
    if any(ivs.values()):
        fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
        for ax, names, title in ((axes[0], contract.DRIVES, 'Drives'),
                                 (axes[1], contract.EMOTIONS, 'Emotions')):
            for name in names:
                if ivs[name]:
                    ax.plot([t for t, _ in ivs[name]], [v for _, v in ivs[name]], label=name)
            ax.set_ylim(-1.05, 1.05)
            ax.axhline(0.0, color='grey', linewidth=0.5)
            ax.set_ylabel(title)
            ax.legend(loc='upper right', fontsize=8)
        axes[1].set_xlabel('time (s)')
        save(fig, 'internal_values.png')
    else:
        notes.append('internal_values.png: no ivs/state or ivs/<name> in the bag')

    if timeline:
        t_end = timeline_end if timeline_end is not None else span[1]
        names = sorted(colours)
        fig, ax = plt.subplots(figsize=(10, 0.4 * len(names) + 1.5))
        runs = segments(timeline, t_end)
        for row, name in enumerate(names):
            ax.broken_barh([(start, end - start) for n, start, end in runs if n == name],
                           (row - 0.4, 0.8), color=colours[name])
        ax.set_yticks(range(len(names)), names)
        ax.set_xlabel('time (s)')
        ax.set_title('Active behaviour')
        save(fig, 'behaviour_timeline.png')
    else:
        notes.append('behaviour_timeline.png: no selection or behaviour in the bag')

    matrices, infos = messages.get('matrix'), messages.get('matrix_info')
    try:
        info = json.loads(infos[-1][2].data) if infos else None
    except ValueError as exc:
        info = None
        notes.append(f'priority_matrix.png: selector/matrix_info is not JSON ({exc})')
    if matrices and isinstance(info, dict):
        msg = matrices[-1][2]
        dims = list(msg.layout.dim)
        rows, cols = (dims[0].size, dims[1].size) if len(dims) >= 2 else (1, len(msg.data))
        data = list(msg.data)[:rows * cols]
        grid = [data[r * cols:(r + 1) * cols] for r in range(rows)]
        labels = matrix_rows(info.get('axes', []), info.get('levels', contract.LEVELS))
        fig, ax = plt.subplots(figsize=(1.0 + 0.6 * cols, 1.5 + 0.18 * rows))
        image = ax.imshow(grid, aspect='auto', cmap='viridis', interpolation='nearest')
        ax.set_xticks(range(cols), info.get('behaviours', [str(c) for c in range(cols)])[:cols],
                      rotation=60, ha='right', fontsize=7)
        if len(labels) == rows:
            ax.set_yticks(range(rows), labels, fontsize=max(3, min(8, int(600 / max(rows, 1)))))
        fig.colorbar(image, ax=ax, label='priority')
        ax.set_title(f'Priority matrix at t = {matrices[-1][0]:.1f} s')
        save(fig, 'priority_matrix.png')
    elif not infos or not matrices:
        notes.append('priority_matrix.png: no selector/matrix + selector/matrix_info in the bag')
    return written, notes


def analyze(bag: str, out_dir: str, namespace: str = ''):
    """Read the bag, write the plots and summary.json; returns (summary, written files, notes)."""
    names = {key: resolve(name, namespace) for key, name in CONTRACT_TOPICS.items()}
    present = bag_topics(bag)
    names = {key: name for key, name in names.items()
             if name in present and names.get(FALLBACK_FOR.get(key)) not in present}
    by_topic = read_messages(bag, topics=names.values(),
                             last_only=[names[k] for k in LAST_ONLY if k in names])
    messages = {key: by_topic[name] for key, name in names.items() if name in by_topic}
    span = time_span(bag)
    summary = summarize(messages, span)
    os.makedirs(out_dir, exist_ok=True)
    written, notes = plot_all(messages, span, out_dir)
    summary_path = os.path.join(out_dir, 'summary.json')
    write_json_atomic(summary_path, summary, indent=1)
    return summary, written + [summary_path], notes


def main(argv=None):
    parser = argparse.ArgumentParser(prog='analyze', description=__doc__.split('\n\n')[0])
    parser.add_argument('bag', help='bag directory (or one .mcap file)')
    parser.add_argument('--out', help='output directory (default BAG/analysis)')
    parser.add_argument('--namespace', default='',
                        help='namespace of the robot whose topics to use')
    args = parser.parse_args(argv)
    out = args.out or os.path.join(
        args.bag if os.path.isdir(args.bag) else os.path.dirname(args.bag), 'analysis')
    try:
        summary, written, notes = analyze(args.bag, out, args.namespace)
    except (BagError, OSError) as exc:
        print(f'analyze: {exc}', file=sys.stderr)
        return 1
    for note in notes:
        print(f'analyze: skipped {note}', file=sys.stderr)
    for path in written:
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())
