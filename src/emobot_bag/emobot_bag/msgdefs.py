"""Message definitions and type hashes as rosbag2 Jazzy stores them in a bag.

rosbag2 writes one MCAP schema per message type with encoding ``ros2msg``: the
.msg file of the type as installed, then, for every type it depends on
(recursively, each once), a line of 80 ``=``, a line ``MSG: <type>`` and that
type's .msg text (rosbag2_cpp LocalMessageDefinitionSource, and
docs/message_definition_encoding.md of ros2/rosbag2). The dependency names are
the field types as the .msg files spell them (``std_msgs/Header``), visited in
sorted order, exactly as rosbag2 does, so a schema written here is byte-for-byte
the one ``ros2 bag record`` writes on the same installation.

The RIHS01 type hash (REP 2011) is the one rosidl computed at build time and
installed beside the .msg file in ``<Type>.json``; rclpy reports the same string
for a publisher's endpoint (tests check that).
"""
import json
import os
import re

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

DELIMITER = '=' * 80 + '\n'
ENCODING = 'ros2msg'

# The first word of a line is a field's type ("foo_msgs/Bar" in "foo_msgs/Bar[] bar");
# the same expression rosbag2 uses, so the same dependencies are found.
_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string'))
_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_TYPE_NAME = re.compile(rf'^({_NAME})/(?:({_NAME})/)?({_NAME})$')


class DefinitionError(LookupError):
    """A message type whose definition is not installed or whose name is malformed."""


def _split(type_name: str):
    """'pkg/msg/Type' or 'pkg/Type' -> (pkg, 'msg', Type)."""
    match = _TYPE_NAME.match(type_name)
    if not match:
        raise DefinitionError(f'message type {type_name!r} is not of the form pkg/msg/Type')
    package, namespace, name = match.groups()
    return package, namespace or 'msg', name


def _interface_file(type_name: str, extension: str) -> str:
    package, namespace, name = _split(type_name)
    try:
        share = get_package_share_directory(package)
    except (PackageNotFoundError, ValueError):
        raise DefinitionError(f'message type {type_name!r}: package {package!r} is not installed '
                              '(looked in AMENT_PREFIX_PATH)') from None
    path = os.path.join(share, namespace, name + extension)
    if not os.path.isfile(path):
        raise DefinitionError(f'message type {type_name!r}: no {path}')
    return path


def _dependencies(text: str, package: str):
    found = set()
    for match in _FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVES:
            continue
        found.add(field_type if '/' in field_type else f'{package}/{field_type}')
    return sorted(found)


def full_definition(type_name: str) -> str:
    """The ``ros2msg`` text of a type with all its dependencies, as rosbag2 writes it."""
    seen = set()
    cache = {}

    def text_of(name):
        if name not in cache:
            with open(_interface_file(name, '.msg'), encoding='utf-8') as handle:
                cache[name] = handle.read()
        return cache[name]

    def append(name, depth):
        if depth <= 0:
            raise DefinitionError(f'message type {type_name!r}: dependencies nest too deep')
        text = text_of(name)
        result = text
        for dependency in _dependencies(text, _split(name)[0]):
            if dependency not in seen:
                seen.add(dependency)
                result += ('\n' + DELIMITER + 'MSG: ' + dependency + '\n'
                           + append(dependency, depth - 1))
        return result

    return append(type_name, 50)


def type_hash(type_name: str) -> str:
    """RIHS01 hash of a type, read from the ``<Type>.json`` rosidl installs."""
    path = _interface_file(type_name, '.json')
    try:
        with open(path, encoding='utf-8') as handle:
            hashes = json.load(handle)['type_hashes']
        package, namespace, name = _split(type_name)
        wanted = f'{package}/{namespace}/{name}'
        for entry in hashes:
            if entry['type_name'] == wanted:
                return entry['hash_string']
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise DefinitionError(f'{path}: no readable type_hashes ({exc})') from None
    raise DefinitionError(f'{path}: type_hashes has no entry for {wanted}')
