"""matrix_dump: print an action-selection matrix as CSV, one row per box.

    scripts/emobot exec emobot_selector matrix_dump [--matrix FILE]

Without --matrix it prints the default, Fig. 10. FILE is an assignment CSV (the
form this tool prints) or a state file saved by the selector (a checkpoint); for
a priority matrix each box shows its winner-takes-all behaviour, for the neural
selector the winner at the box's centre. The header is the
matrix's axes then 'behaviour'; levels are written vL, L, H, vH and behaviours
as canonical ids.
"""
import argparse
import csv
import json
import sys

from emobot_common.cli import writing_to_stdout
from emobot_common.contract import LEVELS

from emobot_selector.layout import MatrixLayout
from emobot_selector.matrix import FIG10_FILE, PRIORITY_FORMAT, PriorityMatrix, read_assignment
from emobot_selector.neural import MLP_FORMAT, NeuralPolicy
from emobot_selector.persistence import StateFileError


def rows_of(path: str):
    """(axes, [(levels..., behaviour)]) of an assignment CSV, a priority JSON
    or a saved network."""
    kind = _json_format(path)
    if kind is not None:
        learnt = (NeuralPolicy.from_file(path)
                  if kind == MLP_FORMAT else PriorityMatrix.load(path)[0])
        layout = learnt.layout
        return layout.axes, [levels + (winner,)
                             for levels, winner in zip(layout.all_box_levels(), learnt.winners())]
    axes, table = read_assignment(path)
    layout = MatrixLayout(axes, LEVELS, sorted(set(table.values())))
    missing = [levels for levels in layout.all_box_levels() if levels not in table]
    if missing:
        raise StateFileError(
            f'{path}: {len(missing)} boxes missing, e.g. {[",".join(m) for m in missing[:3]]}')
    return axes, [levels + (table[levels],) for levels in layout.all_box_levels()]


def _json_format(path: str):
    """The "format" field of a JSON state file ('' if it has none);
    None for a file that is not JSON (a CSV)."""
    try:
        with open(path) as src:
            if src.read(256).lstrip()[:1] != '{':
                return None
            src.seek(0)
            content = json.load(src)
    except OSError as exc:
        raise StateFileError(f'{path}: cannot read: {exc.strerror}') from None
    except json.JSONDecodeError as exc:
        raise StateFileError(f'{path}: not valid JSON ({exc})') from None
    return str(content.get('format', ''))


def main(argv=None):
    return writing_to_stdout(lambda: _main(argv))


def _main(argv):
    parser = argparse.ArgumentParser(prog='matrix_dump', description=__doc__.split('\n\n')[0])
    parser.add_argument('--matrix', default=FIG10_FILE,
                        help='assignment CSV, or a state file saved by the selector '
                             f'({PRIORITY_FORMAT} or {MLP_FORMAT}); default: Fig. 10')
    args = parser.parse_args(argv)
    try:
        axes, rows = rows_of(args.matrix)
    except ValueError as exc:       # StateFileError and a bad layout
        print(f'matrix_dump: {exc}', file=sys.stderr)
        return 1
    out = csv.writer(sys.stdout, lineterminator='\n')
    out.writerow(list(axes) + ['behaviour'])
    out.writerows(rows)
    return 0


if __name__ == '__main__':
    sys.exit(main())
