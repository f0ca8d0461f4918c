"""Writing files so that a crash never leaves one half-written, and reading YAML strictly.

The content goes to a temporary file in the same directory, is flushed to
disk, and then replaces the target with os.replace (atomic on POSIX): a reader
sees the old file or the new one, never a mix. Used for checkpoints, bag
metadata, results and figures alike. The temporary name carries the writer's
pid, so that the temporary file a killed writer left is removed by the next
write of the same target.

Every YAML file of the project (worlds, calibration, the robot, parameter files)
is read by read_yaml, which names the file in every error, refuses an empty
file and a key given twice in one mapping, and reads numbers as YAML 1.2 does
(`2e1` is the number 20, not the string "2e1" of YAML 1.1).
"""
import contextlib
import io
import json
import os
import re
import tempfile

import yaml

from emobot_common import pids


@contextlib.contextmanager
def replacing(path: str):
    """Yield a temporary path beside `path`; once the block succeeds it becomes `path`.

    The temporary name keeps the extension of `path` (matplotlib reads the
    format from it). If the block raises, the temporary file is removed and
    `path` is left as it was.
    """
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    prefix, suffix = '.' + os.path.basename(path) + '.', '.tmp' + os.path.splitext(path)[1]
    remove_stale_temporaries(directory, prefix, suffix)
    handle, tmp = tempfile.mkstemp(prefix=f'{prefix}{os.getpid()}.', suffix=suffix, dir=directory)
    os.close(handle)
    try:
        yield tmp
        with open(tmp, 'rb') as stream:
            os.fsync(stream.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)     # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def remove_stale_temporaries(directory: str, prefix: str, suffix: str) -> list:
    """Remove the temporary files of `replacing` whose writer process is gone
    (killed mid-write)."""
    pattern = re.compile(re.escape(prefix) + r'(\d+)\.[^/]*' + re.escape(suffix) + '$')
    removed = []
    try:
        names = os.listdir(directory)
    except OSError:
        return removed
    for name in names:
        match = pattern.match(name)
        if match and not pids.alive(int(match.group(1))):
            try:
                os.unlink(os.path.join(directory, name))
                removed.append(name)
            except OSError:
                pass
    return removed


def write_atomic(path: str, data) -> None:
    """Write bytes or text to `path` atomically."""
    with replacing(path) as tmp:
        with open(tmp, 'wb' if isinstance(data, bytes) else 'w') as stream:
            stream.write(data)


def write_json_atomic(path: str, content, **dump_options) -> None:
    """Write `content` as JSON (NaN refused) to `path` atomically."""
    write_atomic(path, json.dumps(content, allow_nan=False, **dump_options) + '\n')


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2 exponent numbers and without duplicate keys."""


def _mapping_without_duplicates(loader, node, deep=False):
    loader.flatten_mapping(node)
    first_line = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            seen = first_line.get(key)
        except TypeError:           # an unhashable key: the safe constructor says so itself
            break
        if seen is not None:
            raise yaml.constructor.ConstructorError(
                None, None, f'key {key!r} given twice (first on line {seen})', key_node.start_mark)
        first_line[key] = key_node.start_mark.line + 1
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                              _mapping_without_duplicates)
# YAML 1.1 (PyYAML) needs a dot and a signed exponent: 2e1 and 1.5e3 would be strings.
_StrictLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?(?:\.[0-9]+|[0-9][0-9_]*(?:\.[0-9_]*)?)[eE][-+]?[0-9]+$'),
    list('-+.0123456789'))


def parse_yaml(text: str, source: str = '<string>', what: str = 'file'):
    """Parse YAML text as read_yaml does (errors name `source`)."""
    stream = io.StringIO(text)
    stream.name = source            # PyYAML names the stream in its error marks
    try:
        doc = yaml.load(stream, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise ValueError(f'{source}: not valid YAML ({exc})') from None
    if doc is None:
        raise ValueError(f'{source}: the {what} is empty')
    return doc


def read_yaml(path: str, what: str = 'file'):
    """The parsed content of a YAML file; a ValueError that names the file says why it cannot be
    read (missing, unreadable, not YAML, empty, a key given twice)."""
    try:
        with open(path) as stream:
            text = stream.read()
    except OSError as exc:
        raise ValueError(f'{path}: cannot read {what} ({exc.strerror})') from None
    except UnicodeDecodeError as exc:
        raise ValueError(f'{path}: not a text file ({exc.reason})') from None
    return parse_yaml(text, path, what)
