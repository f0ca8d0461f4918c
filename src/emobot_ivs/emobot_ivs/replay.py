"""ivs_replay: run the IVS core over a recorded input sequence, CSV in, CSV out.

    ivs_replay [--set NAME=VALUE ...] < in.csv > out.csv

Input header `t,active,food,home,distraction` (t in seconds, non-decreasing; the
others 0 or 1). Output header `t,` + the value names of the chosen set (for the
default set: fatigue,hunger,homesickness,curiosity,fear,anger,boredom,happiness),
one row per input row. Row 0 starts from the initial values (Δt = 0); for row k > 0,
Δt = t_k − t_(k−1) and the inputs of row k hold over that interval. --set takes
ivs_node's parameter names. The whole input is checked before anything is written:
a malformed row exits with status 2 and a message naming the row, and stdout
stays empty.
"""
import argparse
import csv
import math
import sys

from emobot_common.cli import writing_to_stdout
from emobot_common.contract import VIRTUAL_SENSORS

from emobot_ivs.ivs import InternalValueSystem
from emobot_ivs.value_sets import Inputs

INPUT_HEADER = ('t',) + VIRTUAL_SENSORS


class InputError(ValueError):
    pass


def read_inputs(lines) -> list:
    """Parse and check the input CSV; return [(t, Inputs)] or raise InputError naming the row."""
    reader = csv.reader(lines)
    header = next(reader, None)
    if header is None or tuple(field.strip() for field in header) != INPUT_HEADER:
        raise InputError(
            f'header must be {",".join(INPUT_HEADER)!r}, got {",".join(header or [])!r}')
    rows, last_t = [], -math.inf
    for index, fields in enumerate(reader):
        where = f'row {index} (line {reader.line_num})'
        if not fields:
            raise InputError(f'{where}: empty row')
        if len(fields) != len(INPUT_HEADER):
            raise InputError(f'{where}: {len(fields)} fields, expected {len(INPUT_HEADER)}')
        try:
            numbers = [float(field) for field in fields]
        except ValueError:
            raise InputError(f'{where}: non-numeric field in {fields}') from None
        t = numbers[0]
        if not math.isfinite(t):
            raise InputError(f'{where}: t = {fields[0]!r} is not finite')
        if t < last_t:
            raise InputError(f'{where}: t = {t!r} goes backwards (previous row t = {last_t!r})')
        for name, value in zip(VIRTUAL_SENSORS, numbers[1:]):
            if value not in (0.0, 1.0):
                raise InputError(f'{where}: {name} = {value!r}, must be 0 or 1')
        rows.append((t, Inputs(*(value == 1.0 for value in numbers[1:]))))
        last_t = t
    return rows


def replay(rows, params: dict = None) -> tuple:
    """Run the core over [(t, Inputs)]; return (value names, [(t, values)])."""
    ivs = InternalValueSystem(params)
    out, previous = [], None
    for t, inputs in rows:
        out.append((t, ivs.step(0.0 if previous is None else t - previous, inputs)))
        previous = t
    return ivs.names, out


def format_rows(names, rows) -> str:
    lines = [','.join(('t',) + tuple(names))]
    lines += [','.join(repr(float(v)) for v in (t,) + tuple(values)) for t, values in rows]
    return '\n'.join(lines) + '\n'


def parse_sets(items) -> dict:
    overrides = {}
    for item in items:
        name, sep, value = item.partition('=')
        if not sep or not name:
            raise ValueError(f'--set {item!r}: expected NAME=VALUE')
        overrides[name.strip()] = value.strip()
    return overrides


def main(argv=None) -> int:
    return writing_to_stdout(lambda: _main(argv))


def _main(argv) -> int:
    parser = argparse.ArgumentParser(prog='ivs_replay', description=__doc__.split('\n\n')[0])
    parser.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                        help="override an IVS parameter by its ivs_node name (repeatable)")
    args = parser.parse_args(argv)
    try:
        names, rows = replay(read_inputs(sys.stdin), parse_sets(args.set))
    except InputError as exc:
        print(f'ivs_replay: input {exc}', file=sys.stderr)
        return 2
    except ValueError as exc:
        print(f'ivs_replay: {exc}', file=sys.stderr)
        return 2
    sys.stdout.write(format_rows(names, rows))
    return 0


if __name__ == '__main__':
    sys.exit(main())
