"""Writing files so that a crash never leaves one half-written.

The content goes to a temporary file in the same directory, is flushed to
disk, and then replaces the target with os.replace (atomic on POSIX): a reader
sees the old file or the new one, never a mix. Used for checkpoints, bag
metadata, results and figures alike.
"""
import contextlib
import json
import os
import tempfile

import yaml


@contextlib.contextmanager
def replacing(path: str):
    """Yield a temporary path beside `path`; once the block succeeds it becomes `path`.

    The temporary name keeps the extension of `path` (matplotlib reads the
    format from it). If the block raises, the temporary file is removed and
    `path` is left as it was.
    """
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    handle, tmp = tempfile.mkstemp(prefix='.' + os.path.basename(path) + '.',
                                   suffix='.tmp' + os.path.splitext(path)[1], dir=directory)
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


def write_atomic(path: str, data) -> None:
    """Write bytes or text to `path` atomically."""
    with replacing(path) as tmp:
        with open(tmp, 'wb' if isinstance(data, bytes) else 'w') as stream:
            stream.write(data)


def write_json_atomic(path: str, content, **dump_options) -> None:
    """Write `content` as JSON (NaN refused) to `path` atomically."""
    write_atomic(path, json.dumps(content, allow_nan=False, **dump_options) + '\n')


def read_yaml(path: str, what: str = 'file'):
    """The parsed content of a YAML file; a ValueError that names the file says why it cannot be read."""
    try:
        with open(path) as stream:
            return yaml.safe_load(stream)
    except OSError as exc:
        raise ValueError(f'{path}: cannot read {what} ({exc.strerror})') from None
    except yaml.YAMLError as exc:
        raise ValueError(f'{path}: not valid YAML ({exc})') from None
