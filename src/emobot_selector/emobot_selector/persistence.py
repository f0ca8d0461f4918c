"""Reading the selector's state files, with errors that name the file.

A checkpoint must never be half-written, whatever moment the process dies at, so
the files are written with emobot_common.files.write_json_atomic: the content goes
to a temporary file in the same directory, is flushed to disk, and replaces the
old file with os.replace (atomic on POSIX). A reader sees either the old
checkpoint or the new one.
"""
import json
import math


class StateFileError(ValueError):
    """A state or matrix file that cannot be used; the message names the file and the entry."""


def read_json(path: str, expected_format: str) -> dict:
    try:
        with open(path) as src:
            content = json.load(src)
    except OSError as exc:
        raise StateFileError(f'{path}: cannot read: {exc.strerror}') from None
    except json.JSONDecodeError as exc:
        raise StateFileError(f'{path}: not valid JSON ({exc})') from None
    if not isinstance(content, dict):
        raise StateFileError(f'{path}: expected a JSON object')
    found = content.get('format')
    if found != expected_format:
        raise StateFileError(f'{path}: field "format" is {found!r}, expected {expected_format!r}')
    return content


def field(content: dict, name: str, path: str, kind=list):
    if name not in content:
        raise StateFileError(f'{path}: field {name!r} missing')
    value = content[name]
    if not isinstance(value, kind):
        raise StateFileError(f'{path}: field {name!r} must be a {kind.__name__}')
    return value


def layout_of(content: dict, path: str, layout_class):
    """The (axes, levels, behaviours) a state file declares, as a layout_class;
    errors name the file."""
    try:
        return layout_class(field(content, 'axes', path), field(content, 'levels', path),
                            field(content, 'behaviours', path))
    except StateFileError:
        raise
    except ValueError as exc:
        raise StateFileError(f'{path}: {exc}') from None


def learner_of(content: dict, path: str) -> dict:
    learner = content.get('learner', {})
    if not isinstance(learner, dict):
        raise StateFileError(f'{path}: field "learner" must be an object')
    return learner


FLOAT32_MAX = 3.4028234663852886e38
"""The largest magnitude a float32 holds: priorities and weights go out as float32
(selector/matrix), so a larger entry would be published as an infinity."""


def finite_rows(rows, n_rows: int, n_cols: int, path: str, name: str, row_label=str):
    """Check a list of lists of finite numbers (within float32) of the given shape;
    return it as floats."""
    if not isinstance(rows, list) or len(rows) != n_rows:
        got = len(rows) if isinstance(rows, list) else type(rows).__name__
        raise StateFileError(f'{path}: field {name!r} has {got} rows, expected {n_rows}')
    out = []
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != n_cols:
            got = len(row) if isinstance(row, list) else type(row).__name__
            raise StateFileError(
                f'{path}: {name} row {i} ({row_label(i)}) has {got} entries, expected {n_cols}')
        for j, value in enumerate(row):
            if (isinstance(value, bool) or not isinstance(value, (int, float))
                    or not math.isfinite(value)):
                raise StateFileError(
                    f'{path}: {name} row {i} ({row_label(i)}) entry {j} is {value!r}, '
                    'expected a finite number')
            if abs(value) > FLOAT32_MAX:
                raise StateFileError(
                    f'{path}: {name} row {i} ({row_label(i)}) entry {j} is {value!r}, out of '
                    f'range (at most {FLOAT32_MAX:.4g} in magnitude, a float32)')
        out.append([float(v) for v in row])
    return out
