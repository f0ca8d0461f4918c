"""ivs_plot: plot the internal values of an ivs_replay output (or any CSV with a t column).

    ivs_plot VALUES.csv OUT.png [--inputs IN.csv] [--title TEXT]

Drives and emotions get a panel each (other value sets one panel); with --inputs
the virtual sensors are drawn as a raster below. VALUES.csv may be '-' for stdin.
The PNG is written atomically.
"""
import argparse
import csv
import sys

from emobot_common.contract import DRIVES, EMOTIONS, VIRTUAL_SENSORS
from emobot_common.files import replacing


def read_columns(lines, source: str) -> dict:
    """{column: [float]} of a CSV with a header; ValueError naming the file and row
    if malformed."""
    reader = csv.reader(lines)
    header = next(reader, None)
    if not header or header[0] != 't':
        raise ValueError(f'{source}: header must start with t, got {header}')
    columns = {name: [] for name in header}
    for index, fields in enumerate(reader):
        if len(fields) != len(header):
            raise ValueError(
                f'{source}: row {index} has {len(fields)} fields, expected {len(header)}')
        try:
            for name, field in zip(header, fields):
                columns[name].append(float(field))
        except ValueError:
            raise ValueError(f'{source}: row {index}: non-numeric field in {fields}') from None
    return columns


def plot_values(values: dict, out_path: str, inputs: dict = None, title: str = None):
    """Draw {t: [...], name: [...]} (and optionally the virtual sensor columns) to out_path
    as PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    names = [name for name in values if name != 't']
    groups = [g for g in ([n for n in names if n in DRIVES], [n for n in names if n in EMOTIONS])
              if g]
    rest = [n for n in names if n not in DRIVES + EMOTIONS]
    groups += [rest] if rest else []
    ratios = [3] * len(groups) + ([1] if inputs else [])
    fig, axes = plt.subplots(len(ratios), 1, sharex=True,
                             figsize=(11, 2.4 * len(groups) + (1.5 if inputs else 0)),
                             gridspec_kw={'height_ratios': ratios}, squeeze=False)
    minutes = [t / 60.0 for t in values['t']]
    for ax, group, label in zip(axes[:, 0], groups, ('drives', 'emotions', 'values')):
        for name in group:
            ax.plot(minutes, values[name], label=name, linewidth=1.0)
        ax.set_ylim(-1.05, 1.05)
        ax.axhline(0.0, color='grey', linewidth=0.5)
        ax.set_ylabel(label if len(groups) > 1 else 'value')
        ax.legend(loc='upper right', ncol=len(group), fontsize='small')
        ax.grid(alpha=0.3)
    if inputs:
        ax = axes[-1, 0]
        t_in = [t / 60.0 for t in inputs['t']]
        for row, name in enumerate(VIRTUAL_SENSORS):
            ax.fill_between(t_in, row + 0.1, [row + 0.1 + 0.8 * v for v in inputs[name]],
                            step='pre', linewidth=0)
        ax.set_yticks([row + 0.5 for row in range(len(VIRTUAL_SENSORS))], VIRTUAL_SENSORS)
        ax.set_ylim(0, len(VIRTUAL_SENSORS))
    axes[-1, 0].set_xlabel('time (min)')
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    try:
        with replacing(out_path) as tmp:
            fig.savefig(tmp, format='png', dpi=100)
    finally:
        plt.close(fig)


def _read(path: str) -> dict:
    if path == '-':
        return read_columns(sys.stdin, 'stdin')
    with open(path, newline='') as handle:
        return read_columns(handle, path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='ivs_plot', description=__doc__.split('\n\n')[0])
    parser.add_argument('values', help="ivs_replay output CSV, or '-' for stdin")
    parser.add_argument('out', help='PNG to write')
    parser.add_argument('--inputs',
                        help='the input CSV (t,active,food,home,distraction) to draw below')
    parser.add_argument('--title')
    args = parser.parse_args(argv)
    try:
        values = _read(args.values)
        inputs = _read(args.inputs) if args.inputs else None
        if inputs and not set(VIRTUAL_SENSORS) <= set(inputs):
            raise ValueError(f'{args.inputs}: needs the columns {list(VIRTUAL_SENSORS)}')
        plot_values(values, args.out, inputs, args.title)
    except (OSError, ValueError) as exc:
        print(f'ivs_plot: {exc}', file=sys.stderr)
        return 2
    return 0
